# The seed's planar quadrotor (eq. 35) written in its rotor forces f1, f2, as a model comes
# from the airframe: mass m, arm length L, inertia J. The partition's input combinations hold
# parameters (u_z1 = (f1 + f2)/m is the seed's u1, u_z2 = L (f2 - f1)/J its u2), so P depends
# on them; its determinant is guarded at run time like every divisor.
name: planar_quadrotor_rotors
order: 2
coordinates: [x, z, theta]
inputs: [f1, f2]
parameters: {g: 9.8, m: 1.5, L: 0.25, J: 0.02}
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
  z: {characteristic: s^2+16*s+64, transfer: 8/(s+8), reference: 0.5*sin(2*t)}
simulation: {duration: 10, initial: {x: 0, "x'": 0}}
units: {x: m, z: m, theta: rad, f1: N, f2: N}
# Each rotor pushes, up to 0.8 of the weight: together 1.6 g of climb (the C target's control
# step holds u_z1 and clips the forces within them, as hofa sim does).
limits: {f1: [0, 0.8*m*g], f2: [0, 0.8*m*g]}
