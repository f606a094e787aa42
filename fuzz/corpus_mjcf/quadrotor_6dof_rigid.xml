<!-- The rigid-body 6-DOF quadrotor of models/quadrotor_6dof_rigid.yaml as MuJoCo sees it: a
     frame of mass m = 1.2 kg and principal inertias Ix = Iy = 0.0213, Iz = 0.0412 kg m^2 on a
     free joint whose damping k = 0.1 is the linear drag (and a rotational damping the mixer
     cancels), four rotors in "+" at L = 0.2 m pushing along the frame's z, each with a yaw
     torque c = 0.016 m times its thrust (rotors 1 and 3 one way, 2 and 4 the other). No
     geometry collides: nothing but the rigid body. -->
<mujoco model="quadrotor_6dof_rigid">
  <option gravity="0 0 -9.81" timestep="0.001"/>
  <worldbody>
    <body name="frame">
      <joint name="root" type="free" damping="0.1"/>
      <inertial pos="0 0 0" mass="1.2" diaginertia="0.0213 0.0213 0.0412"/>
      <geom type="box" size="0.2 0.02 0.01" contype="0" conaffinity="0" mass="0"/>
      <geom type="box" size="0.02 0.2 0.01" contype="0" conaffinity="0" mass="0"/>
      <site name="rotor1" pos="0.2 0 0"/>
      <site name="rotor2" pos="0 0.2 0"/>
      <site name="rotor3" pos="-0.2 0 0"/>
      <site name="rotor4" pos="0 -0.2 0"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="rotor1" site="rotor1" gear="0 0 1 0 0 0.016"/>
    <motor name="rotor2" site="rotor2" gear="0 0 1 0 0 -0.016"/>
    <motor name="rotor3" site="rotor3" gear="0 0 1 0 0 0.016"/>
    <motor name="rotor4" site="rotor4" gear="0 0 1 0 0 -0.016"/>
  </actuator>
</mujoco>
