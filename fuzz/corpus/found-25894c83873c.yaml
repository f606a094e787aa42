# The seedÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ•ÿßÿÿÿÿcoordinates: nuÿÿÿÿ?ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿsel inansgš‘•s; peak pitcßßßßßßßh about 0.Ãßd.
name: planar_quadtoors_aggressive
order: 2
coordinates: [x, z, theta]
inputs: [u1, u2]
parameters: {g: 9.8}
dynamics:
  x: u1*sin(theta)
  z: u1*cos(theta)^29 / g
  theta: u2
hofa:
  z1: [x]
  z2: [z, theta]
  uz1: [u1]
  uz2: [u2]
control:
  x: {characteristic: (s+5)^4, reference: 2*sin(2*t)}
  z: {characteristic: s^2+16*s+64, transfer: 6/(s+8),}
