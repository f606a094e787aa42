# The planar quadrotor in thrust and torque (as planar_quadrotor_forces.yaml) holding a point with
# integral action (docs/design.md §2 "Integral action"): each loop integrates its tracking error,
# so its characteristic is one degree higher, and a constant disturbance or a parameter error
# leaves no steady error. The references step to a held point: x from 0 to 1 m over [1, 3] s,
# z from 0 to 0.5 m over [0.5, 2.5] s.
name: planar_quadrotor_integral
order: 2
coordinates: [x, z, theta]
inputs: [F, tau]
parameters: {g: 9.8, m: 1.5, I: 0.02, fmax: 25}
dynamics:
  x: F*sin(theta)/m
  z: F*cos(theta)/m - g
  theta: tau/I
hofa:
  z1: [x]
  z2: [z, theta]
  uz1: [F]
  uz2: [tau]
control:
  x: {characteristic: (s+3)^5, integral: true, reference: smoothstep((t - 1)/2)}
  z: {characteristic: (s+4)^3, integral: true, reference: 0.5*smoothstep((t - 0.5)/2)}
simulation: {duration: 10}
units: {x: m, z: m, theta: rad, F: N, tau: N*m}
# The thrust and torque the rotors give; at a limit the integrals hold (anti-windup).
limits: {F: [0, fmax], tau: [-1, 1]}
