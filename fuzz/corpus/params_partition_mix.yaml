name: mix
order: 2
coordinates: [x, z, theta]
inputs: [f1, f2]
parameters: {g: 49/5, m: 1.5, k: 2, L: 1/4, J: 0.02}
dynamics:
  x: (f1 + f2)*sin(theta)/m
  z: (f1 + f2)*cos(theta)/m - g
  theta: L*(f2 - f1)/J
hofa:
  z1: [x]
  z2: [z + k*x, theta]
  uz1: [(f1 + f2)/m]
  uz2: [L*f2 - L*f1]
control:
  x: {characteristic: (s+6)^4, reference: t^2/10}
  z2: {characteristic: s^2+16*s+64, reference: cos(t)}
