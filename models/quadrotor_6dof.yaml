# A 6-DOF quadrotor, Euler angles ZYX, second order, with linear drag and gyroscopic
# coupling (vector modified HOFA): z1 = (x, y), z2 = (z, phi, theta, psi),
# u_z1 = (F, tau_psi), u_z2 = (tau_phi, tau_theta); the leftover outputs are z and psi.
name: quadrotor_6dof
order: 2
coordinates: [x, y, z, phi, theta, psi]
inputs: [F, tau_phi, tau_theta, tau_psi]
parameters: {m: 1.2, g: 9.81, kx: 0.1, ky: 0.1, kz: 0.15, Ix: 0.0213, Iy: 0.0213, Iz: 0.0412}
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
  x: {characteristic: (s+3)^4, reference: sin(0.5*t)}
  y: {characteristic: (s+3)^4, reference: 1 - cos(0.5*t)}
  z: {characteristic: (s+4)^2, reference: 0.3*sin(t)}
  psi: {characteristic: (s+4)^2, reference: 0.2*sin(0.5*t)}
simulation: {duration: 10}
units: {x: m, y: m, z: m, phi: rad, theta: rad, psi: rad}
# The observer, with a lumped disturbance on every coordinate (wind, mass and inertia errors).
observer: {bandwidth: 30, disturbances: [x, y, z, phi, theta, psi]}
