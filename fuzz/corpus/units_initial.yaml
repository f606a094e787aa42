name: units
order: 2
coordinates: [x]
inputs: [F]
parameters: {M: 2.5, b: 0.1}
dynamics:
  x: (F - b*x')/M
control:
  x: {characteristic: (s+3)^2, transfer: 9/(s+3)^2, reference: 1 - exp(-2*t)}
simulation: {duration: 5, initial: {x: Pi/8, "x'": -sqrt(2)/3}}
units: {x: m, F: N, t: s}
