name: free_particle_polar
description: >
  Free particle in polar coordinates, Example 2.13: L = m/2 (r_dot**2 + r**2
  theta_dot**2). The motion is a straight line, r cos(theta) = a t + b and
  r sin(theta) = c t + d (2.113)-(2.114), and m r**2 theta_dot is conserved.
parameters:
  m: {value: 1.5, units: kg, description: particle mass}
coordinates: [r, theta]
kinetic: m/2*(r_dot**2 + r**2*theta_dot**2)
outputs:
  x: r*cos(theta)
  y: r*sin(theta)
  angular_momentum: p_theta
checks:
  runs:
    - name: straight line   # r=1, theta=0, r_dot=0.5, theta_dot=1: x = 1 + 0.5 t, y = t
      t_end: 10
      initial: {r: 1, theta: 0, r_dot: 0.5, theta_dot: 1}
      expect:
        x: 1 + 0.5*t
        y: t
        angular_momentum: {value: m*r**2*theta_dot, tol: 1e-12}
      conserved: {angular_momentum: 1e-9, energy: 1e-9}
