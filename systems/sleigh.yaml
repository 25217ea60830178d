name: sleigh
description: >
  Chaplygin's sleigh (Section 2.8, Figure 2.13): a rigid body of mass m and
  polar inertia J about its mass centre G, sliding on a frictionless plane on a
  skate C a distance l behind G that cannot move sideways. Coordinates are the
  position (x, y) of G and the yaw psi; the skate constraint is the zero
  lateral quasi-velocity v of C. Example 2.21: l = 0.1, m = 1, J = 0.1,
  E = 2 J (U = 2 m/s), u0 = +-1.99 m/s, omega(0) = 0.6 rad/s, 3.5 s.
parameters:
  m: {value: 1.0, units: kg, description: sleigh mass}
  J: {value: 0.1, units: kg m^2, description: polar moment of inertia about G}
  l: {value: 0.1, units: m, description: distance from the skate C to G}
  E: {value: 2.0, units: J, description: energy of the runs}
  u0: {value: 1.99, units: m/s, description: initial skate speed}
coordinates: [{x: {units: m}}, {y: {units: m}}, {psi: {units: rad}}]   # G and the yaw
kinetic: m/2*(x_dot**2 + y_dot**2) + J/2*psi_dot**2          # (2.208)
quasi_velocities:         # velocities of the skate C in body axes, (2.74) at C
  u: x_dot*cos(psi) + y_dot*sin(psi)
  v: -x_dot*sin(psi) + y_dot*cos(psi) - l*psi_dot
  omega: psi_dot
constraints:
  skate: {quasi: v}       # (2.209): the skate does not slip sideways
independent_speeds: [u, omega]   # the minimal form embeds the constraint in (u, omega)
outputs:
  speed: {value: u, units: m/s}
  yaw_rate: {value: omega, units: rad/s}
  F_r: {value: -lambda_skate, units: N}    # the skate reaction along e_y (2.204); v = 0 is -(2.209)
  ellipse: {value: (J/m + l**2)*omega**2 + u**2, units: m^2/s^2}    # (2.222): = U**2
  x_C: {value: x - l*cos(psi), units: m}
  y_C: {value: y - l*sin(psi), units: m}
checks:
  let:
    U: sqrt(2*E/m)
    r: l*sqrt(2*m*E)/(J + m*l**2)
    w0: sqrt((2*E/m - u0**2)/(J/m + l**2))                  # omega(0) from (2.223)
    k2: 1 + J/(m*l**2)
    F_max: E*(k2 - 1)/(l*k2**(3/2))      # (2.227) prints E(1 - k**2): the sign is a typo
    rho: u0/U
  agree_forms: [multipliers, minimal, quasi, hamilton]
  agree_tol: 1e-8
  runs:
    - name: u0 = +1.99
      t_end: 3.5
      samples: 351
      initial: {u: u0, omega: w0}
      plot: [[x, y], [x_C, y_C]]          # mass centre and skate (2.207): eomgen check --plot DIR
      expect:
        speed: {value: U*(u0 + U*tanh(r*t))/(U + u0*tanh(r*t)), tol: 1e-8}        # (2.220)
        yaw_rate: {value: U*w0/(U*cosh(r*t) + u0*sinh(r*t)), tol: 1e-8}           # (2.224)
        psi:                                                                        # (2.225)
          value: >
            2*U*w0/(r*sqrt(U**2 - u0**2))*(atan((U*tanh(r*t/2) + u0)/sqrt(U**2 - u0**2))
            - atan(u0/sqrt(U**2 - u0**2)))
          tol: 1e-8
        F_r:            # (2.226) with sqrt(1 - rho**2) where the seed prints sqrt(1 - u0/U)
          value: 2*F_max*sqrt(1 - rho**2)*(rho*cosh(r*t) + sinh(r*t))/(rho*sinh(r*t) + cosh(r*t))**2
          tol: 1e-8
        ellipse: {value: U**2, tol: 1e-8}
      bounded:
        abs(F_r): F_max                                                          # (2.227)
      conserved: {energy: 1e-9}
    - name: u0 = -1.99
      t_end: 3.5
      samples: 351
      parameters: {u0: -1.99}
      initial: {u: u0, omega: w0}
      plot: [[x, y], [x_C, y_C]]
      expect:
        speed: {value: U*(u0 + U*tanh(r*t))/(U + u0*tanh(r*t)), tol: 1e-8}
        yaw_rate: {value: U*w0/(U*cosh(r*t) + u0*sinh(r*t)), tol: 1e-8}
        psi:
          value: >
            2*U*w0/(r*sqrt(U**2 - u0**2))*(atan((U*tanh(r*t/2) + u0)/sqrt(U**2 - u0**2))
            - atan(u0/sqrt(U**2 - u0**2)))
          tol: 1e-8
        F_r:
          value: 2*F_max*sqrt(1 - rho**2)*(rho*cosh(r*t) + sinh(r*t))/(rho*sinh(r*t) + cosh(r*t))**2
          tol: 1e-8
        ellipse: {value: U**2, tol: 1e-8}
        abs(speed): {value: 0, from: 1.65, to: 1.65, tol: 0.02}   # u crosses zero near 1.65 s
      bounded:
        abs(F_r): F_max
      conserved: {energy: 1e-9}
