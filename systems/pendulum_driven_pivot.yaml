name: pendulum_driven_pivot
description: >
  The pendulum of Example 2.12 with its pivot driven along x by the explicit
  input x_P = u(t) = A sin(w t), constraint (2.99). eomgen substitutes u(t) in
  the Lagrangian (2.100); the swing equation is (2.101) and the force that
  drives the pivot, d/dt(∂L/∂xP_dot) - ∂L/∂xP, is the constraint force (2.105).
parameters:
  m: {value: 1.0, units: kg, description: bob mass}
  l: {value: 0.8, units: m, description: rod length}
  g: {value: 9.81, units: m/s^2, description: gravitational acceleration}
  A: {value: 0.1, units: m, description: pivot amplitude}
  w: {value: 5.0, units: rad/s, description: pivot angular frequency}
coordinates: [theta]
inputs:
  xP: {expression: A*sin(w*t), reaction: k_xP}
lagrangian: m/2*(xP_dot**2 + 2*l*xP_dot*theta_dot*cos(theta) + l**2*theta_dot**2) + m*g*l*cos(theta)
checks:
  accelerations:
    theta: -(xP_ddot*cos(theta) + g*sin(theta))/l     # (2.101)
  runs:
    - name: driven swing
      t_end: 20
      initial: {theta: 0.5, theta_dot: 0}
      expect:
        k_xP: {value: m*(xP_ddot + l*theta_ddot*cos(theta) - l*theta_dot**2*sin(theta)), tol: 1e-10}  # (2.105)
    - name: pivot at rest is the plain pendulum
      t_end: 10
      parameters: {A: 0}
      initial: {theta: 0.5, theta_dot: 0}
      conserved: {energy: 1e-8}
