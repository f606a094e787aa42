# A Skydio X2 (docs/figures/x2_adapted.xml) as the rigid body of models/quadrotor_6dof_rigid.yaml
# at its mass, turning half a circle of yaw in about a second at t = 3 s while it flies the
# rigid body's circle: its yaw asks each rotor for more than its hover thrust of 3.25 N, which
# its rotors of 0 to 13 N cannot give below 0; the law allocates within them (docs/mujoco.md).
name: x2_adapted
order: 2
coordinates: [x, y, z, phi, theta, psi]
inputs: [F, nu_phi, nu_theta, nu_psi]
parameters: {m: 1.325, g: 9.81, k: 0.1}
dynamics:
  x: -(k/m)*x' + (cos(phi)*sin(theta)*cos(psi) + sin(phi)*sin(psi))*F/m
  y: -(k/m)*y' + (cos(phi)*sin(theta)*sin(psi) - sin(phi)*cos(psi))*F/m
  z: -(k/m)*z' + cos(phi)*cos(theta)*F/m - g
  phi: nu_phi
  theta: nu_theta
  psi: nu_psi
hofa:
  z1: [x, y]
  z2: [z, phi, theta, psi]
  uz1: [F, nu_psi]
  uz2: [nu_phi, nu_theta]
control:
  x: {characteristic: (s+3)^4, reference: sin(0.5*t)}
  y: {characteristic: (s+3)^4, reference: 1 - cos(0.5*t)}
  z: {characteristic: (s+4)^2, reference: 0.3*sin(t)}
  psi: {characteristic: (s+4)^2, reference: 3.14159*(1 + tanh((t - 3)/0.25))/2}
simulation: {duration: 10}
units: {x: m, y: m, z: m, phi: rad, theta: rad, psi: rad}
# The MJCF model (docs/figures/x2_adapted.xml) and its mixer as the rigid body's
# (models/quadrotor_6dof_rigid.yaml): the torques of the computed-torque law, then the four
# thrusts of the X2's rectangle (arms a = 0.18 m in y, b = 0.14 m in x, yaw coefficient c).
mujoco:
  model: x2_adapted.xml
  coordinates:
    x: {joint: root, part: x}
    y: {joint: root, part: y}
    z: {joint: root, part: z}
    phi: {joint: root, part: roll}
    theta: {joint: root, part: pitch}
    psi: {joint: root, part: yaw}
  constants: {Ix: 0.03665, Iy: 0.02541, Iz: 0.06053, a: 0.18, b: 0.14, c: 0.0201}
  quantities:
    p: phi' - sin(theta)*psi'
    q: cos(phi)*theta' + sin(phi)*cos(theta)*psi'
    r: -sin(phi)*theta' + cos(phi)*cos(theta)*psi'
    p_rate: nu_phi - sin(theta)*nu_psi - cos(theta)*theta'*psi'
    q_rate: cos(phi)*nu_theta + sin(phi)*cos(theta)*nu_psi - sin(phi)*phi'*theta' + cos(phi)*cos(theta)*phi'*psi' - sin(phi)*sin(theta)*theta'*psi'
    r_rate: -sin(phi)*nu_theta + cos(phi)*cos(theta)*nu_psi - cos(phi)*phi'*theta' - sin(phi)*cos(theta)*phi'*psi' - cos(phi)*sin(theta)*theta'*psi'
    tau_x: Ix*p_rate + (Iz - Iy)*q*r + k*p
    tau_y: Iy*q_rate + (Ix - Iz)*r*p + k*q
    tau_z: Iz*r_rate + (Iy - Ix)*p*q + k*r
  actuators:
    thrust1: F/4 - tau_x/(4*a) + tau_y/(4*b) - tau_z/(4*c)
    thrust2: F/4 + tau_x/(4*a) + tau_y/(4*b) + tau_z/(4*c)
    thrust3: F/4 + tau_x/(4*a) - tau_y/(4*b) - tau_z/(4*c)
    thrust4: F/4 - tau_x/(4*a) - tau_y/(4*b) + tau_z/(4*c)
