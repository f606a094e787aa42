# Spong's single-link flexible-joint arm (original HOFA, Sec. II-B, Assumption 1):
#   I q1'' + MgL sin(q1) + k (q1 - q2) = 0,   J q2'' - k (q1 - q2) = u,
# q1 the link angle, q2 the motor angle, u the motor torque. z1 = q1 sees z2 = q2 linearly.
name: flexible_joint
order: 2
coordinates: [q1, q2]
inputs: [u]
parameters: {I: 0.031, J: 0.004, MgL: 0.8, k: 7.13}
dynamics:
  q1: -(MgL/I)*sin(q1) - (k/I)*(q1 - q2)
  q2: (k/J)*(q1 - q2) + u/J
hofa:
  z1: [q1]
  z2: [q2]
  uz1: []
  uz2: [u]
control:
  q1: {characteristic: (s+8)^4, reference: 0.5*sin(t)}
simulation: {duration: 10}
units: {q1: rad, q2: rad}
