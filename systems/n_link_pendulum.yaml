name: n_link_pendulum
description: >
  Planar N-link pendulum of point masses m on massless rods of length l,
  with absolute angles theta[i] from the downward vertical. Used by the
  benchmark (eomgen derive --set N=8 ...); the energy is conserved.
parameters:
  N: {value: 3, integer: true, description: number of links}
  m: {value: 1.0, units: kg, description: mass of each bob}
  l: {value: 1.0, units: m, description: length of each rod}
  g: {value: 9.81, units: m/s^2, description: gravitational acceleration}
coordinates: [{"theta[1..N]": {units: rad}}]
kinetic: >
  sum(m/2*(sum(l*cos(theta[j])*theta_dot[j], j, 1, i)**2
         + sum(l*sin(theta[j])*theta_dot[j], j, 1, i)**2), i, 1, N)
potential: -sum(m*g*sum(l*cos(theta[j]), j, 1, i), i, 1, N)
checks:
  runs:
    - name: chaotic swing
      t_end: 10
      initial: {"theta[1]": 1.0, "theta_dot[1]": 0.5}
      conserved: {energy: 1e-8}
