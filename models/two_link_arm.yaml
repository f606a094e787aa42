# A planar two-link arm (fully actuated, Prop. 1), given in manipulator form
# M(q) q'' + h(q, q') = tau; hofa forms q'' = M^-1 (tau - h) itself. Uniform links: centres
# of mass at lc1, lc2, inertias I1, I2 about them; joint angles from the horizontal.
name: two_link_arm
order: 2
coordinates: [q1, q2]
inputs: [tau1, tau2]
parameters: {m1: 1.0, m2: 0.8, l1: 1.0, lc1: 0.5, lc2: 0.4, I1: 0.0833, I2: 0.0427, g: 9.81}
manipulator:
  mass_matrix:
    - [m1*lc1^2 + m2*(l1^2 + lc2^2 + 2*l1*lc2*cos(q2)) + I1 + I2, m2*(lc2^2 + l1*lc2*cos(q2)) + I2]
    - [m2*(lc2^2 + l1*lc2*cos(q2)) + I2, m2*lc2^2 + I2]
  bias:
    - -m2*l1*lc2*sin(q2)*(2*q1'*q2' + q2'^2) + (m1*lc1 + m2*l1)*g*cos(q1) + m2*lc2*g*cos(q1 + q2)
    - m2*l1*lc2*sin(q2)*q1'^2 + m2*lc2*g*cos(q1 + q2)
control:
  q1: {characteristic: (s+5)^2, reference: 0.5*sin(t)}
  q2: {characteristic: (s+5)^2, reference: 0.3*sin(2*t)}
simulation: {duration: 10}
units: {q1: rad, q2: rad}
# The MJCF model (models/two_link_arm.xml): a motor on each joint.
mujoco:
  model: two_link_arm.xml
  coordinates: {q1: shoulder, q2: elbow}
  actuators: {shoulder: tau1, elbow: tau2}
