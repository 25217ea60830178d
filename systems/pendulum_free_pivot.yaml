name: pendulum_free_pivot
description: >
  Planar pendulum of Example 2.12 whose pivot P slides freely along the x-axis:
  Lagrangian (2.95), plus the kinetic energy mP/2 xP_dot**2 of the carriage
  that carries P (with mP = 0 the mass matrix m l**2 sin(theta)**2 is singular
  at theta = 0: a massless pivot transmits no horizontal force). The coordinate
  x_P is cyclic, so the momentum (2.98), here (m + mP) xP_dot + m l theta_dot
  cos(theta), is conserved, and so is the energy.
parameters:
  m: {value: 1.0, units: kg, description: bob mass}
  mP: {value: 0.5, units: kg, description: mass of the pivot carriage}
  l: {value: 0.8, units: m, description: rod length}
  g: {value: 9.81, units: m/s^2, description: gravitational acceleration}
coordinates: [xP, theta]
lagrangian: m/2*(xP_dot**2 + 2*l*xP_dot*theta_dot*cos(theta) + l**2*theta_dot**2) + mP/2*xP_dot**2 + m*g*l*cos(theta)
outputs:
  momentum_x: p_xP              # ∂L/∂xP_dot, derived by eomgen
checks:
  accelerations:
    theta: -(xP_ddot*cos(theta) + g*sin(theta))/l     # (2.97)
  runs:
    - name: large swing with a moving pivot
      t_end: 20
      initial: {xP: 0, theta: 1.2, xP_dot: 0.3, theta_dot: 0}
      expect:
        momentum_x: {value: (m + mP)*xP_dot + m*l*theta_dot*cos(theta), tol: 1e-12}    # (2.98)
      conserved: {momentum_x: 1e-9, energy: 1e-8}
