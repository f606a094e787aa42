# The seed model: the 3-DOF planar quadrotor of eq. (35), with u1 = (f1+f2)/m and
# u2 = (f2-f1)/J, and the closed-loop design of eq. (43)-(44).
name: planar_quadrotor_zero_crossing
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
  z: {characteristic: s^2+16*s+64, transfer: 8/(s+8), reference: sin(t)*sin(2*t)*sin(3*t)}
simulation: {duration: 10, initial: {x: 0, "x'": 0}}
units: {x: m, z: m, theta: rad}
limits: {u1: [0.1*g, 3*g]}
