# A ball on a beam, designed on the approximate model (r'' = -B g sin(theta), the centripetal
# term r theta'^2 left out so that the method applies) and flown on the full one by its plant:
# section (docs/spec.md "The flown plant"): the law meets the world it was not derived on.
name: ball_beam
order: 2
coordinates: [r, theta]
inputs: [u]
parameters: {g: 9.81, B: 0.7143}  # B = m / (m + J_ball / R^2): 5/7 for a solid ball
dynamics:
  r: -B*g*sin(theta)
  theta: u
hofa:
  z1: [r]
  z2: [theta]
  uz2: [u]
control:
  r: {characteristic: (s+2)^4, reference: 0.3*sin(0.5*t)}
simulation: {duration: 20}
units: {r: m, theta: rad, u: rad/s^2}
plant:
  dynamics:
    r: B*(r*theta'^2 - g*sin(theta))
