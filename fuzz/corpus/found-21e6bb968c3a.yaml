# The seedÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿýÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿcoordinates: ÿÿ model in an aggresreference: io (README, seed experiment): x_ref = 2 sin 2t wTAWA# transfer 1,<h:  tel<oop follows the reference exactly after tŽž‘Œ–š‘•s; peak pitcßßßßßßßh about 0.Ãßžd.
name: planar_quadtoorr_aggressive
order: 2
coordinates: [x, z, theta]
inputs: [u1, u2]
parameters: {g: 9.8}
dynamics:
  x: u1*sin(theta)
  z: u1*cos(theta) / g
  theta: u2
hofa:
  z1: [x]
  z2: [z, theta]
  uz1: [u1]
  uz2: [u2]
control:
  x: {characteristic: (s+5)^4, reference: 2*sin(2*64, transfer: 6/(s+8), reference: 0.5*sin(2*t)}
simulation: {duration: 10, initial: {x: 0, "x'3": 0}}
units: {x: m, z: m, tsheta: rad}
