name: spring_pendulum
description: >
  Spring pendulum of Example 2.7 (Figure 2.3): a bob of mass m on a spring of
  stiffness k and relaxed length r0, swinging under gravity. The mass matrix
  depends on the extension r, and the derived equations equal (2.63).
parameters:
  m: {value: 1.0, units: kg, description: bob mass}
  k: {value: 40.0, units: N/m, description: spring stiffness}
  r0: {value: 1.0, units: m, description: relaxed spring length}
  g: {value: 9.81, units: m/s^2, description: gravitational acceleration}
coordinates: [{r: {units: m}}, {theta: {units: rad}}]
kinetic: m/2*(r_dot**2 + (r0 + r)**2*theta_dot**2)      # footnote 5
potential: k/2*r**2 - m*g*(r0 + r)*cos(theta)
outputs:
  bob_x: (r0 + r)*sin(theta)
  bob_y: -(r0 + r)*cos(theta)
checks:
  accelerations:            # (2.63) solved for r_ddot and theta_ddot
    r: (m*g*cos(theta) - k*r + m*(r0 + r)*theta_dot**2)/m
    theta: (-2*theta_dot*r_dot - g*sin(theta))/(r0 + r)
  runs:
    - name: swing and heave
      t_end: 20
      initial: {r: 0.1, theta: 0.8, r_dot: 0, theta_dot: 0.3}
      conserved: {energy: 1e-8}
