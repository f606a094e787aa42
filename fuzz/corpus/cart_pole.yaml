name: cart_pole
order: 2
coordinates: [x, theta]
inputs: [u]
parameters: {g: 9.8}
dynamics:
  x: u
  theta: g*sin(theta) - u*cos(theta)
control:
  x: {characteristic: (s+2)^4}
