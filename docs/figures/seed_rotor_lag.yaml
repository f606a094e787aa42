# The seed (models/planar_quadrotor.yaml, without its MJCF mapping) flown with first-order lags
# on its thrust and its pitch acceleration, both of time constant tau: the law is the seed's,
# derived on the model without lag; bench/rotor_lag.sh sweeps tau (--plant tau=...) for
# docs/plants.md.
name: seed_rotor_lag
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
  x: {characteristic: (s+6)^4, transfer: 36/(s+6)^2, reference: sin(t)}
  z: {characteristic: s^2+16*s+64, transfer: 8/(s+8), reference: 0.5*sin(2*t)}
simulation: {duration: 10, initial: {x: 0, "x'": 0}}
units: {x: m, z: m, theta: rad}
observer: {bandwidth: 30, disturbances: [x, z, theta]}
plant: {parameters: {tau: 0.02}, lag: {u1: tau, u2: tau}}
