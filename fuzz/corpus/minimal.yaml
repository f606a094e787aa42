name: x
order: 2
coordinates: [a]
inputs: [u]
dynamics:
  a: u
control:
  a: {characteristic: (s+1)^2}
