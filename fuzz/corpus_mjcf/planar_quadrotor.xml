<!-- The seed's planar quadrotor (models/planar_quadrotor.yaml) as MuJoCo sees it: a frame of
     mass m = 0.5 kg and pitch inertia J = 0.0025 kg m^2 on slides x and z and a pitch hinge
     (about +y, so that the thrust axis is (sin theta, 0, cos theta)), with two rotors at -+L =
     0.15 m pushing along the frame's z. No geometry collides: nothing but the rigid body. -->
<mujoco model="planar_quadrotor">
  <option gravity="0 0 -9.8" timestep="0.001"/>
  <worldbody>
    <body name="frame">
      <joint name="slide_x" type="slide" axis="1 0 0"/>
      <joint name="slide_z" type="slide" axis="0 0 1"/>
      <joint name="pitch" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="0.5" diaginertia="0.0025 0.0025 0.0045"/>
      <geom type="box" size="0.15 0.02 0.01" contype="0" conaffinity="0" mass="0"/>
      <site name="rotor1" pos="-0.15 0 0"/>
      <site name="rotor2" pos="0.15 0 0"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="rotor1" site="rotor1" gear="0 0 1 0 0 0"/>
    <motor name="rotor2" site="rotor2" gear="0 0 1 0 0 0"/>
  </actuator>
</mujoco>
