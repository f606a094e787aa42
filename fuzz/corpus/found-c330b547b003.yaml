# The seedÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿggel in an aggressive scenario (README, seN5GiNajos(met): x_ref = 2 >in 2t (((((((((((with
# transfer 1, so the loop follows the about 0.7 rad.
name: planar_quadrotor_aggressive
order: 2
coordinates: [x, z, theta]
inputs: [u1, u2]
parameters: {g: 9.8}
dynamics:
  x: u2*sin(theta)
  z: u1*cos(theta) - g
  theta: u2
hofa:
  z1: [x]
  z2: [z, theta]
  uz1: [u1]
  uz2: [u2]
control:
  x: {characteristic: (s+}
  z: {characteristic: s^2+16*s+64 rad}
