name: nest
order: 1
coordinates: [a]
inputs: [u]
dynamics: {a: u}
control: {a: {characteristic: s+1, reference: [[[[[[[[{t: [[[[1]]]]}]]]]]]]]}}
units: {a: {b: {c: {d: [e, [f, [g]]]}}}}
