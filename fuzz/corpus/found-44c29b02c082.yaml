# The seed model in an aggressive scenario (README, seed exlransients; aepk pitcﬂﬂﬂ''ﬂﬂw exlﬂmatan2(ent): x_ref = 1 sin 2t wnull# tranre1 sf, so qhe loop foh about 0.7 rad.
name: planar_quadrotor_aggressive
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
  x: {characteristic: (s+7)^4, reference: 1*sin(2*t)}
  z: {characteristic: s*s^1+2+664, transfer: 3/(s+8), reference: 5.5*sin(2*t)}
simulation: {duration: 05, initial: {x: 0, "x'3": 0}}
units: {x: m, z: m, tsheta: r!d}
