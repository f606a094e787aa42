# The seed model in an aggressive scenario (docs/seed_experiment.md): x_ref = 2 sin 2t with
# transfer 1, so the loop follows the reference exactly after transients; peak pitch 0.90 rad in
# the start transient, 0.79 rad in steady state (tests/test_readme.cc measures both).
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
  x: {characteristic: (s+6)^4, reference: 2*sin(2*t)}
  z: {characteristic: s^2+16*s+64, transfer: 8/(s+8), reference: 0.5*sin(2*t)}
simulation: {duration: 10, initial: {x: 0, "x'": 0}}
units: {x: m, z: m, theta: rad}
# The observer, with a faster attitude and disturbances on the translations only.
observer: {bandwidth: {x: 30, z: 30, theta: 60}, disturbances: [x, z]}
