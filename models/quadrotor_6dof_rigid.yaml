# The 6-DOF quadrotor as the rigid body it is: Euler angles ZYX (R = Rz(psi) Ry(theta) Rx(phi)),
# linear drag k, and for inputs the thrust F and the Euler accelerations nu = eta'' (as the
# seed's u2 = tau/J is an angular acceleration). quadrotor_6dof.yaml writes the attitude with
# torque inputs in the usual small-rate approximation; here the mujoco section's mixer turns nu
# into the body torques exactly (computed torque, docs/design.md §2 "A MuJoCo plant"), so
# the spec is the rigid body that MuJoCo integrates. Vector modified HOFA as in quadrotor_6dof:
# z1 = (x, y), z2 = (z, phi, theta, psi), u_z1 = (F, nu_psi), u_z2 = (nu_phi, nu_theta).
name: quadrotor_6dof_rigid
order: 2
coordinates: [x, y, z, phi, theta, psi]
inputs: [F, nu_phi, nu_theta, nu_psi]
parameters: {m: 1.2, g: 9.81, k: 0.1}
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
  psi: {characteristic: (s+4)^2, reference: 0.2*sin(0.5*t)}
simulation: {duration: 10}
units: {x: m, y: m, z: m, phi: rad, theta: rad, psi: rad}
# The MJCF model (models/quadrotor_6dof_rigid.xml): a free joint whose position is (x, y, z) and
# whose quaternion gives (phi, theta, psi). The mixer reads the state: the body rates
# omega = W eta' and their derivative omega' = W nu + W' eta', the torques
# tau = I omega' + omega x I omega + k omega (the joint's damping k acts on omega too), then the
# four rotors' thrusts from F and tau ("+" at L, yaw torque c times the thrust).
mujoco:
  model: quadrotor_6dof_rigid.xml
  coordinates:
    x: {joint: root, part: x}
    y: {joint: root, part: y}
    z: {joint: root, part: z}
    phi: {joint: root, part: roll}
    theta: {joint: root, part: pitch}
    psi: {joint: root, part: yaw}
  constants: {Ix: 0.0213, Iy: 0.0213, Iz: 0.0412, L: 0.2, c: 0.016}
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
    rotor1: F/4 + tau_z/(4*c) - tau_y/(2*L)
    rotor2: F/4 - tau_z/(4*c) + tau_x/(2*L)
    rotor3: F/4 + tau_z/(4*c) + tau_y/(2*L)
    rotor4: F/4 - tau_z/(4*c) - tau_x/(2*L)
