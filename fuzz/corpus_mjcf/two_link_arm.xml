<!-- The two-link arm of models/two_link_arm.yaml as MuJoCo sees it: hinges about -y (angles from
     the horizontal, positive up), links of masses m1 = 1 and m2 = 0.8 kg with centres at
     lc1 = 0.5 and lc2 = 0.4 m and inertias I1 = 0.0833 and I2 = 0.0427 kg m^2 about them,
     link 2 at l1 = 1 m, a motor on each joint. -->
<mujoco model="two_link_arm">
  <option gravity="0 0 -9.81" timestep="0.001"/>
  <worldbody>
    <body name="link1">
      <joint name="shoulder" type="hinge" axis="0 -1 0"/>
      <inertial pos="0.5 0 0" mass="1.0" diaginertia="0.001 0.0833 0.0833"/>
      <body name="link2" pos="1.0 0 0">
        <joint name="elbow" type="hinge" axis="0 -1 0"/>
        <inertial pos="0.4 0 0" mass="0.8" diaginertia="0.001 0.0427 0.0427"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder" joint="shoulder"/>
    <motor name="elbow" joint="elbow"/>
  </actuator>
</mujoco>
