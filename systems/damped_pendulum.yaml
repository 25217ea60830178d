name: damped_pendulum
description: >
  Simple pendulum with the linear damping force -c theta_dot of Example 2.16
  as a generalized (polygenic) force (2.49)-(2.50). The force breaks the
  time-reversal symmetry (2.180): the energy decreases monotonically.
parameters:
  m: {value: 1.0, units: kg, description: bob mass}
  l: {value: 1.0, units: m, description: rod length}
  g: {value: 9.81, units: m/s^2, description: gravitational acceleration}
  c: {value: 0.2, units: N m s, description: damping coefficient}
coordinates: [theta]
kinetic: m*l**2/2*theta_dot**2
potential: -m*g*l*cos(theta)
forces:
  theta: -c*theta_dot
outputs:
  dissipation: -c*theta_dot**2        # dE/dt
checks:
  runs:
    - name: decaying swing
      t_end: 30
      samples: 1201
      initial: {theta: 2.5, theta_dot: 0}
      decreasing: {energy: 1e-12}
    - name: undamped reference
      t_end: 10
      parameters: {c: 0}
      initial: {theta: 2.5, theta_dot: 0}
      conserved: {energy: 1e-8}
