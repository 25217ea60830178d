name: rigid_body
description: >
  A free rigid body in a uniform gravity field (Example 2.9): mass m, inertia
  tensor J about its mass centre in body axes (a general symmetric matrix),
  mass-centre position (x, y, z) with z up, orientation by yaw theta, pitch mu
  and roll phi. The quasi-velocities are the body-axis velocities u, v, w and
  angular velocities omega_x, omega_y, omega_z of the map printed before
  (2.79). Gravity exerts no moment about the mass centre, so the centre falls
  on a parabola while the body tumbles torque-free: energy and the magnitude
  of the angular momentum J omega about the mass centre are conserved.
parameters:
  m: {value: 2.0, units: kg, description: mass}
  g: {value: 9.81, units: m/s^2, description: gravity}
  Jxx: {value: 0.30, units: kg m^2, description: body-axis inertia}
  Jyy: {value: 0.50, units: kg m^2}
  Jzz: {value: 0.60, units: kg m^2}
  Jxy: {value: 0.02, units: kg m^2, description: products of inertia}
  Jyz: {value: 0.03, units: kg m^2}
  Jxz: {value: 0.05, units: kg m^2}
  u0: {value: 1.0, units: m/s, description: initial velocity in body axes}
  v0: {value: -0.5, units: m/s}
  w0: {value: 3.0, units: m/s}
  p0: {value: 0.4, units: rad/s, description: initial angular velocity in body axes}
  q0: {value: -0.3, units: rad/s}
  r0: {value: 0.6, units: rad/s}
coordinates: [x, y, z, theta, mu, phi]
# T = m/2 |r_dot|^2 + 1/2 omega^T J omega, omega in body axes from rows 4-6 of alpha^T
kinetic: >
  m/2*(x_dot**2 + y_dot**2 + z_dot**2)
  + Jxx/2*(phi_dot - sin(mu)*theta_dot)**2
  + Jyy/2*(cos(mu)*sin(phi)*theta_dot + cos(phi)*mu_dot)**2
  + Jzz/2*(cos(mu)*cos(phi)*theta_dot - sin(phi)*mu_dot)**2
  + Jxy*(phi_dot - sin(mu)*theta_dot)*(cos(mu)*sin(phi)*theta_dot + cos(phi)*mu_dot)
  + Jyz*(cos(mu)*sin(phi)*theta_dot + cos(phi)*mu_dot)*(cos(mu)*cos(phi)*theta_dot - sin(phi)*mu_dot)
  + Jxz*(phi_dot - sin(mu)*theta_dot)*(cos(mu)*cos(phi)*theta_dot - sin(phi)*mu_dot)
potential: m*g*z
quasi_velocities:         # v = alpha^T q_dot, the matrix printed before (2.79)
  u: cos(theta)*cos(mu)*x_dot + sin(theta)*cos(mu)*y_dot - sin(mu)*z_dot
  v: >
    (-sin(theta)*cos(phi) + cos(theta)*sin(mu)*sin(phi))*x_dot
    + (cos(theta)*cos(phi) + sin(theta)*sin(mu)*sin(phi))*y_dot + cos(mu)*sin(phi)*z_dot
  w: >
    (sin(theta)*sin(phi) + cos(theta)*sin(mu)*cos(phi))*x_dot
    + (-cos(theta)*sin(phi) + sin(theta)*sin(mu)*cos(phi))*y_dot + cos(mu)*cos(phi)*z_dot
  omega_x: -sin(mu)*theta_dot + phi_dot
  omega_y: cos(mu)*sin(phi)*theta_dot + cos(phi)*mu_dot
  omega_z: cos(mu)*cos(phi)*theta_dot - sin(phi)*mu_dot
outputs:
  h_squared: >
    (Jxx*omega_x + Jxy*omega_y + Jxz*omega_z)**2 + (Jxy*omega_x + Jyy*omega_y + Jyz*omega_z)**2
    + (Jxz*omega_x + Jyz*omega_y + Jzz*omega_z)**2
  pitch: mu
checks:
  let:
    h0: (Jxx*p0 + Jxy*q0 + Jxz*r0)**2 + (Jxy*p0 + Jyy*q0 + Jyz*r0)**2 + (Jxz*p0 + Jyz*q0 + Jzz*r0)**2
    E0: m/2*(u0**2 + v0**2 + w0**2) + (Jxx*p0**2 + Jyy*q0**2 + Jzz*r0**2)/2 + Jxy*p0*q0 + Jyz*q0*r0 + Jxz*p0*r0
  agree_forms: [lagrange, quasi]
  agree_tol: 1e-8
  runs:
    - name: tumbling fall
      t_end: 4.0
      samples: 201
      initial: {u: u0, v: v0, w: w0, omega_x: p0, omega_y: q0, omega_z: r0}
      expect:     # from level attitude the body axes are the world axes at t = 0
        x: {value: u0*t, tol: 1e-8}
        y: {value: v0*t, tol: 1e-8}
        z: {value: w0*t - g*t**2/2, tol: 1e-8}
        z_dot: {value: w0 - g*t, tol: 1e-8}
        z_ddot: {value: -g, tol: 1e-8}     # the quasi form writes q_ddot from v and v_dot
        x_ddot: {value: 0, tol: 1e-8}
        energy: {value: E0, tol: 1e-8}     # quasi form: z integrates through the rotating axes
        h_squared: {value: h0, tol: 1e-9}
      bounded:
        abs(pitch): 1.2
      conserved: {energy: 1e-8}
