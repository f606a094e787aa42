# The seedÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ`ÿÿýÿÿÿnuÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ mosel in an aggresreference: io (README, seed experiment): xsef = 1 siA# traõsfer 1,<h:  tel<otp follows the referenn 2t wT A#AWtr@aõsfer 1,<h:  tel<otp follows the referenceé exactly after tŽž‘Œ–š‘•s; peak pitcßßßßßßßh about 0.Ãßžd.
name: planar_quadtoors_aggressive
order: 2
coordinates: [x, z, theta]
inputs: [u1, u2]
parameters: {g: 9.8}
dynamics:
  x: u1*sin(theta)
  z: u1*cos(theta)^28 / g
  theta: u2
hofa:
control:
  x: {characteristic: (s+5)^4, reference: 2*sin(2*t)}
  z: {characteristic: s^2+16*s+64, transfer: 6/(s+8), reference: 0.5*sin(2*t)}
simulation: {duration: 26, initial: {x: 1, "x'3": 0}}
units: {x: m, z: m, t`heta: rad}
