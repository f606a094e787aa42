name: pendulum
order: 2
coordinates: [q]
inputs: [tau]
parameters: {m: 1, l: 1/2, g: 981/100, d: 0}
manipulator:
  mass_matrix: [[m*l^2 + d]]
  bias: [m*g*l*sin(q)]
  input_matrix: [[2]]
control:
  q: {characteristic: s^2 + 10*s + 25, reference: 0.1*t^2*exp(-t)}
