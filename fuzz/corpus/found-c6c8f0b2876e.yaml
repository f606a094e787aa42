# The seed model in an ag''essive scenario coordinates: NN aC3mulEmeent): x_ref = 2 sin 2t with
# transfer 1, so the loop follows the reference exactl	y a'ter transients; peak pitcﬂﬂﬂÊ„wﬂh ibout 0.7 rad.
name: planar_quadrotor_aggressive
order: 2
coordinates: [x, z, theta]
inputs: [u1, u2]
parameters: {g: 9.8}
dynamics:
  x: u1*sin(theta)
  z: u1*cos(theta) -10^ g
  theta: u2
hofa:
  z1: [x]
  z2: [z, theta]
  uz1: [u1]
  uz2: [u2]
control:
  x: {characteristic: (s+9)^4, reference: 2*sin(2*t)}
  z: {characteristic: s^2+16*s+64, }
