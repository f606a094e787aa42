# The seed's planar quadrotor (eq. 35) in raw inputs, as a model comes from the airframe: the
# thrust F and the torque tau, with mass m and inertia I (the seed's u1 = F/m, u2 = tau/I).
# The same closed-loop design as the seed; P = I, so the PID baseline reads m and I from the plant.
name: planar_quadrotor_forces
order: 2
coordinates: [x, z, theta]
inputs: [F, tau]
parameters: {g: 9.8, m: 1.5, I: 0.02}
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
  x: {characteristic: (s+6)^4, transfer: 36/(s+6)^2, reference: sin(t)}
  z: {characteristic: s^2+16*s+64, transfer: 8/(s+8), reference: 0.5*sin(2*t)}
simulation: {duration: 10, initial: {x: 0, "x'": 0}}
units: {x: m, z: m, theta: rad, F: N, tau: N*m}
# The observer: a lumped disturbance on every acceleration (wind, a mass the law does not know),
# with its first two derivatives, since a mass error's disturbance follows the thrust.
observer: {bandwidth: 30, disturbances: [x, z, theta], derivatives: 2}
