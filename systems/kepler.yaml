name: kepler
description: >
  The Kepler problem of Example 2.15: a unit point mass in the inverse-square
  central field of strength kappa, in polar coordinates. Energy, the angular
  momentum p_theta = r**2 theta_dot and the Laplace-Runge-Lenz vector
  K = r_dot x H - kappa r_hat are conserved.
parameters:
  kappa: {value: 1.0, units: m^3/s^2, description: field strength}
coordinates: [r, theta]
kinetic: (r_dot**2 + (r*theta_dot)**2)/2
potential: -kappa/r
outputs:
  H: p_theta                                              # r**2 theta_dot
  K_x: (p_theta*r*theta_dot - kappa)*cos(theta) + p_theta*r_dot*sin(theta)
  K_y: (p_theta*r*theta_dot - kappa)*sin(theta) - p_theta*r_dot*cos(theta)
analysis:                 # eomgen analyse tests each by {F, H} = 0 (2.139)
  integrals:
    p_theta: r**2*theta_dot
    K_x: (p_theta*r*theta_dot - kappa)*cos(theta) + p_theta*r_dot*sin(theta)
    K_y: (p_theta*r*theta_dot - kappa)*sin(theta) - p_theta*r_dot*cos(theta)
checks:
  runs:
    - name: three turns of an ellipse (eccentricity 0.44)
      t_end: 45
      samples: 901
      initial: {r: 1, theta: 0, r_dot: 0, theta_dot: 1.2}
      expect:
        H: {value: r**2*theta_dot, tol: 1e-12}
        K_x: {value: 0.44, tol: 1e-8}        # initially (1.44 - 1) along x
        K_y: {value: 0, tol: 1e-8}
      conserved: {energy: 1e-9, H: 1e-9, K_x: 1e-8, K_y: 1e-8}
