# The poorly tuned conventional controller of the seed paper, Sec. V, Figs. 3-4: `hofa sim
# --baseline pid` on this spec flies the cascaded PD whose gains give its linearization at hover
# the design below, eq. (44)'s loops with every pole three times slower: x 4/(s+2)^2 with
# characteristic (s+2)^4 (inner attitude PD 8, 24; outer position PD 4/3, 2/3), z 2/(s+2) with
# characteristic s^2+4s+4. Same model and references as models/planar_quadrotor.yaml; only its
# PID is used (docs/paper_figures.md).
name: planar_quadrotor_poorly_tuned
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
  x: {characteristic: (s+2)^4, transfer: 4/(s+2)^2, reference: sin(t)}
  z: {characteristic: s^2+4*s+4, transfer: 2/(s+2), reference: 0.5*sin(2*t)}
simulation: {duration: 10, initial: {x: 0, "x'": 0}}
units: {x: m, z: m, theta: rad}
