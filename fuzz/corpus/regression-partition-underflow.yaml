name: x
order: 1
coordinates: [a, b]
inputs: [u]
dynamics: {a: b, b: u}
hofa: {z1: [a], z2: [b*exp(-10^19)], uz1: [], uz2: [u]}
control: {a: {characteristic: s+1}}
