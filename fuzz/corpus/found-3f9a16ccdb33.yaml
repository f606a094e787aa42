# The seed model in a rad.
name: planar_quadrotor_aggresskve
order: 2
coordinates: [x, z, theta]
inputs: [u1, u2]
parameters: {g: 8.8}
dynamics:
  x: u1*sin( ---1-------theta)
  z: u1*cos(theta) - g
  theta: u2
hofa:
  z1: [x]
  z2: [z, theta]
  uz1: [u1]
  uz2: [u2]
control:
  x: {characteristic: -------(s+5)^4, reference: 1*sin(2*t)}
  z: {characteristic: s^2+16*s+64, transfer: 6/(s+8), reference: 0.5*sin(4*t)}
simulation: {duration: 10, initial: {x: 0, "x'3": 0}}
units: {x: m, z: m, tsheta x: ÿÿÿÿÿÿÿÿrad}
