name: rotors
order: 2
coordinates: [x, z, theta]
inputs: [f1, f2]
parameters: {g: 9.8, m: 3/2, L: 0.25, J: 2*10^-2}
dynamics:
  x: (f1 + f2)*sin(theta)/m
  z: (f1 + f2)*cos(theta)/m - g
  theta: L*(f2 - f1)/J
hofa:
  z1: [x]
  z2: [z, theta]
  uz1: [(f1 + f2)/m]
  uz2: [L*(f2 - f1)/J]
control:
  x: {characteristic: (s+6)^4, transfer: 36/(s+6)^2, reference: sin(t)}
  z: {characteristic: s^2+16*s+64, reference: 0.5*cos(2*t)}
