name: x
order: 1
coordinates: [a]
inputs: [u]
dynamics: {a: u}
control: {a: {characteristic: s+1}}
simulation: {initial: {a: exp(1000)}}
