<!-- A Skydio X2 as hofa flies it (docs/mujoco.md), written from the published parameters of
     MuJoCo Menagerie's skydio_x2/x2.xml: its mass of 1.325 kg (four rotors of 0.25 kg and a body
     of 0.325 kg), its rotors at (-+0.14, -+0.18) m pushing along the frame's z, each with a yaw
     torque of 0.0201 m times its thrust, and each rotor's ctrlrange of 0 to 13 N. Adapted for a
     spec's rigid body: the inertia of those parts (as ellipsoids) about their centre of mass,
     principal (products of inertia dropped), with the free joint there; the yaw directions
     diagonal (rotors 1 and 3 one way, 2 and 4 the other: Menagerie's x2.xml turns 1 and 4 alike,
     which ties yaw to roll, and hofa check says so); no meshes, no fluid, nothing collides, and
     a damping of 0.1 on the joint as the spec's linear drag. -->
<mujoco model="x2_adapted">
  <option gravity="0 0 -9.81" timestep="0.001"/>
  <worldbody>
    <body name="x2">
      <joint name="root" type="free" damping="0.1"/>
      <inertial pos="0 0 0" mass="1.325" diaginertia="0.03665 0.02541 0.06053"/>
      <geom type="box" size="0.16 0.04 0.02" contype="0" conaffinity="0" mass="0"/>
      <site name="thrust1" pos="-0.14 -0.18 0"/>
      <site name="thrust2" pos="-0.14 0.18 0"/>
      <site name="thrust3" pos="0.14 0.18 0"/>
      <site name="thrust4" pos="0.14 -0.18 0"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="thrust1" site="thrust1" gear="0 0 1 0 0 -0.0201" ctrllimited="true" ctrlrange="0 13"/>
    <motor name="thrust2" site="thrust2" gear="0 0 1 0 0 0.0201" ctrllimited="true" ctrlrange="0 13"/>
    <motor name="thrust3" site="thrust3" gear="0 0 1 0 0 -0.0201" ctrllimited="true" ctrlrange="0 13"/>
    <motor name="thrust4" site="thrust4" gear="0 0 1 0 0 0.0201" ctrllimited="true" ctrlrange="0 13"/>
  </actuator>
</mujoco>
