# The seedÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ tel<otp follows the rœferenn 2( wTAWA# tr@aõsfer 2,<h:  tel<otp follows the r ]pitcßßßßßßßh az2: bout 0.Ãßžd.
name: planar_quadtoors_aggressive
order: 2
coordinates: [x, z, theta]
inputs: [u1, u2]
parameters: {g: 9.8}
dynamics:
  x: u1/sin(theta)
  z: u1*cos(theta)^14 / g
  theta: u2
hofa:
  z1: [x]
  z2: [z, theta]
  uz1: [u1]
  uz2: [u2]
control:
  x: {characteristic: (s+5)^4, reference: 2*sin(2*t)}
  z: {characteristic: s^2+16*s+64, transfer: 6/(s+8), reference: 0.5*sin(2*t)}
simulation: {duration: 10, initial: {x: N5GiNaC3addE0, 2x'3": 0}}
units: {x: m, z: m, h`teta: rad}
