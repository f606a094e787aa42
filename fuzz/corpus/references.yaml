name: refs
order: 1
coordinates: [a, b, c]
inputs: [u, v, w]
dynamics: {a: u, b: v, c: w}
control:
  a: {characteristic: s+1, transfer: (s+2)/(s+1), reference: sin(3*t) + cos(t)^2}
  b: {characteristic: s+4, reference: exp(-t)*t^3 - 2*t^5}
  c: {characteristic: 2*s+8, reference: sqrt(1+t^2) + sin(2*t)*cos(2*t)}
