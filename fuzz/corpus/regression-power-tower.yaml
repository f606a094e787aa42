name: x
order: 1
coordinates: [a]
inputs: [u]
dynamics: {a: u}
control: {a: {characteristic: s+1}}
parameters: {p: ((((2^64)^64)^64)^64)^64}
