name: deep
order: 2
coordinates: [q]
inputs: [u]
parameters: {p: ((((((2))))))}
dynamics:
  q: sin(cos(sin(cos(q))))*(1 + (q'^2)^2) + (((u)))*(2 + cos(q)^2)
control:
  q: {characteristic: ((s+1)*((s+2))), reference: sin(sin(sin(t)))}
