name: spherical_pendulum
description: >
  A point mass m on a massless rod of length l, free to swing in every
  direction: theta is the polar angle from the downward vertical, phi the
  azimuth. T = m l^2/2 (theta_dot^2 + sin(theta)^2 phi_dot^2), so the mass
  matrix m l^2 diag(1, sin(theta)^2) is singular at both equilibria,
  theta = 0 and theta = pi, where phi has no inertia. A conical motion at
  theta0 has phi_dot^2 = g/(l cos(theta0)).
parameters:
  m: {value: 1.0, units: kg}
  l: {value: 1.0, units: m}
  g: {value: 9.81, units: m/s^2}
coordinates: [theta, phi]
gravity: [0, 0, -g]
bodies:
  bob:
    mass: m
    position: [l*sin(theta)*cos(phi), l*sin(theta)*sin(phi), -l*cos(theta)]
