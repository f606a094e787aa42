# The seed model: the 3-DOF planar quadrotor of eq. (35), with u1 = (f1+f2)/m and
# u2 = (f2-f1)/J, and the closed-loop design of eq. (43)-(44).
name: planar_quadrotor
order: 2
coordinates: [x, z, theta]
inputs: [u1, u2]
parameters: {g: 9.8}
dynamics:
  x: u1*sin(theta)
  z: u1*cos(theta) - g
  theta: u2
hofa:
  z1: [x]
  z2: [z, theta]
  uz1: [u1]
  uz2: [u2]
control:
  x: {characteristic: (s+6)^4, transfer: 36/(s+6)^2, reference: sin(t)}
  z: {characteristic: s^2+16*s+64, transfer: 8/(s+8), reference: 0.5*sin(2*t)}
simulation: {duration: 10, initial: {x: 0, "x'": 0}}
units: {x: m, z: m, theta: rad}
# The extended-state observer (docs/design.md §2): error poles at -30 rad/s per coordinate and a
# lumped disturbance on each coordinate's acceleration, which the rejecting law cancels.
observer: {bandwidth: 30, disturbances: [x, z, theta]}
# The MJCF model (models/planar_quadrotor.xml) that `hofa check --plant mujoco` compares the
# dynamics with and `hofa sim --plant mujoco` flies: the spec's u1 = thrust/m and u2 = torque/J
# mixed into the two rotors' thrusts (rotor1 at -L, rotor2 at +L).
mujoco:
  model: planar_quadrotor.xml
  coordinates: {x: slide_x, z: slide_z, theta: pitch}
  actuators: {rotor1: m*u1/2 + J*u2/(2*L), rotor2: m*u1/2 - J*u2/(2*L)}
  constants: {m: 0.5, J: 0.0025, L: 0.15}
