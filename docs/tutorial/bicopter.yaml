# A planar bicopter: two rotors at arm L either side of the centre of mass, each pushing along
# the body's z axis with a force f1 (left) or f2 (right); mass m, inertia J about the pitch axis.
name: bicopter
order: 2
coordinates: [x, z, theta]
inputs: [f1, f2]
parameters: {g: 9.8, m: 1.2, L: 0.2, J: 0.015}
dynamics:
  x: -(f1 + f2)*sin(theta)/m
  z: (f1 + f2)*cos(theta)/m - g
  theta: L*(f2 - f1)/J
hofa: {z1: [x], z2: [z, theta], uz1: [f1 + f2], uz2: [-f1 + f2]}
control:
  x: {characteristic: (s+4)^4, reference: sin(0.5*t)}
  z: {characteristic: (s+4)^2, reference: 0.2*sin(t)}
limits: {f1: [0, 0.8*m*g], f2: [0, 0.8*m*g]}
units: {x: m, z: m, theta: rad, f1: N, f2: N}
