# The bicopter in rotor forces on 0..7 N rotors, flown along tanh steps (docs/design.md "Real
# conditions"): its differential (attitude) command saturates a rotor in the climbs, where the
# allocated law keeps the attitude command and gives up thrust; test
# Sim.TheTightBicopterKeepsItsAttitudeOnItsRotorsLimits flies it.
name: bicopter_tight
order: 2
coordinates: [x, z, theta]
inputs: [f1, f2]
parameters: {g: 9.81, m: 1.2, L: 0.2, J: 0.015, cx: 0.3, cz: 0.4, fmax: 7}
dynamics:
  x: (f1 + f2)*sin(theta)/m - cx*x'/m
  z: (f1 + f2)*cos(theta)/m - g - cz*z'/m
  theta: L*(f2 - f1)/J
hofa:
  z1: [x]
  z2: [z, theta]
  uz1: [(f1 + f2)/m]
  uz2: [L*(f2 - f1)/J]
control:
  x:
    characteristic: (s+3)^4
    reference: 1 + tanh((t - 2.5)/0.4) + 1 + tanh((t - 5.5)/0.4) - 2*(1 + tanh((t - 9)/0.5))
  z:
    characteristic: (s+4)^2
    reference: 1 + 0.25*(1 + tanh((t - 2.5)/0.4)) - 0.25*(1 + tanh((t - 5.5)/0.4))
simulation: {duration: 12, initial: {z: 1}}
units: {x: m, z: m, theta: rad, f1: N, f2: N}
limits: {f1: [0, fmax], f2: [0, fmax]}
