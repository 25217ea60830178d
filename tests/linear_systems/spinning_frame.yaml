name: spinning_frame
description: A point mass on an isotropic spring in the plane, its speeds in the axes of a freely spinning wheel.
parameters:
  m: 1.0
  k: 4.0
  J: 0.5
  w0: 3.0
coordinates: [x, y, z, theta]
kinetic: m/2*(x_dot**2 + y_dot**2 + z_dot**2) + J/2*theta_dot**2
potential: k/2*(x**2 + y**2)
quasi_velocities:
  u: x_dot*cos(theta) + y_dot*sin(theta)
  v: -x_dot*sin(theta) + y_dot*cos(theta)
  w: theta_dot
  s: z_dot
constraints:
  plane: {quasi: s}
independent_speeds: [u, v, w]
