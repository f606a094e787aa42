# The 6-DOF quadrotor of quadrotor_6dof.yaml flying a waypoint mission with a yaw turn: from
# hover at the origin up to 2 m, to (4, 0) while turning to face along the next leg (yaw 90
# degrees), to (4, 4), back over the diagonal turning to face forward again, and down to the
# start; a stop at each waypoint, along the minimum-crackle path (the x and y loops read r''''
# of their references: docs/spec.md "mission").
name: quadrotor_6dof_mission
order: 2
coordinates: [x, y, z, phi, theta, psi]
inputs: [F, tau_phi, tau_theta, tau_psi]
parameters: {m: 1.2, g: 9.81, kx: 0.1, ky: 0.1, kz: 0.15, Ix: 0.0213, Iy: 0.0213, Iz: 0.0412, Fmax: 30}
dynamics:
  x: -(kx/m)*x' + (cos(phi)*sin(theta)*cos(psi) + sin(phi)*sin(psi))*F/m
  y: -(ky/m)*y' + (cos(phi)*sin(theta)*sin(psi) - sin(phi)*cos(psi))*F/m
  z: -(kz/m)*z' + cos(phi)*cos(theta)*F/m - g
  phi: ((Iy - Iz)/Ix)*theta'*psi' + tau_phi/Ix
  theta: ((Iz - Ix)/Iy)*phi'*psi' + tau_theta/Iy
  psi: ((Ix - Iy)/Iz)*phi'*theta' + tau_psi/Iz
hofa:
  z1: [x, y]
  z2: [z, phi, theta, psi]
  uz1: [F, tau_psi]
  uz2: [tau_phi, tau_theta]
control:
  x: {characteristic: (s+3)^4}
  y: {characteristic: (s+3)^4}
  z: {characteristic: (s+4)^2}
  psi: {characteristic: (s+4)^2}
mission:
  waypoints:
    - {t: 0, x: 0, y: 0, z: 0, psi: 0}
    - {t: 3, x: 0, y: 0, z: 2, psi: 0, derivatives: rest}
    - {t: 7, x: 4, y: 0, z: 2, psi: 1.5707963267948966, derivatives: rest}
    - {t: 11, x: 4, y: 4, z: 2, psi: 1.5707963267948966, derivatives: rest}
    - {t: 15, x: 0, y: 0, z: 2, psi: 0, derivatives: rest}
    - {t: 18, x: 0, y: 0, z: 0, psi: 0}
simulation: {duration: 20}
units: {x: m, y: m, z: m, phi: rad, theta: rad, psi: rad, F: N, tau_phi: N*m, tau_theta: N*m, tau_psi: N*m}
limits: {F: [0, Fmax]}
