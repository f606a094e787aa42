# A planar bicopter in rotor forces (f1 at -L, f2 at +L, each 0..7 N) with linear drag, flying a
# waypoint mission: hover at (0, 1), then (2, 1.5) at 4 s, (4, 1) at 8 s and back to (0, 1) at
# 12 s, at rest at both ends, along the minimum-crackle path through the waypoints (the x loop
# reads r'''' of its reference: docs/spec.md "mission").
name: bicopter_mission
order: 2
coordinates: [x, z, theta]
inputs: [f1, f2]
parameters: {g: 9.81, m: 1.2, L: 0.2, J: 0.015, cx: 0.3, cz: 0.4, fmax: 7}
dynamics:
  x: (f1 + f2)*sin(theta)/m - cx*x'/m
  z: (f1 + f2)*cos(theta)/m - g - cz*z'/m
  theta: L*(f2 - f1)/J
hofa:
  z1: [x]
  z2: [z, theta]
  uz1: [(f1 + f2)/m]
  uz2: [L*(f2 - f1)/J]
control:
  x: {characteristic: (s+3)^4}
  z: {characteristic: (s+4)^2}
mission:
  waypoints:
    - {t: 0, x: 0, z: 1}
    - {t: 4, x: 2, z: 1.5}
    - {t: 8, x: 4, z: 1}
    - {t: 12, x: 0, z: 1}
simulation: {duration: 14, initial: {z: 1}}
units: {x: m, z: m, theta: rad, f1: N, f2: N}
limits: {f1: [0, fmax], f2: [0, fmax]}
