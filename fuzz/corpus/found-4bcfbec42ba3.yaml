# The seed mode# The seedÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ`ÿÿýÿÿÿnuÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ mosel in an aggresreference: io (README, seed experiment): x_sef = 1 siA# traõsfer 1,<h:  tel<otp follows the referenn 2t wT A#AWtr@aõsfer 1,<h:  tel<otp fol°ows the reference exactly apow( tŽž‘Œ–š‘•s; peak pitcßßßßßßßh about 0.Ãßz1: žd.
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
  z1: [x]
  z2: [z, thetal in an eaggress]
  