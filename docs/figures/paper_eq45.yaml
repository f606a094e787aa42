# The faster HOFA design of the seed paper, Sec. V, eq. (45): x_a = 10/(s+10) x_ref and
# z_a = 12/(s+12) z_ref, on the planar quadrotor of eq. (35) and the references of eq. (43)-(44)'s
# run (models/planar_quadrotor.yaml). The paper gives the transfers only; the characteristic
# polynomials are ours, of the degrees the method needs (4 for x = z1, 2 for z): every pole at the
# transfer's, (s+10)^4 and (s+12)^2. docs/paper_figures.md (Figs. 5-6) flies it.
name: planar_quadrotor_eq45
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
  x: {characteristic: (s+10)^4, transfer: 10/(s+10), reference: sin(t)}
  z: {characteristic: (s+12)^2, transfer: 12/(s+12), reference: 0.5*sin(2*t)}
simulation: {duration: 10, initial: {x: 0, "x'": 0}}
units: {x: m, z: m, theta: rad}
