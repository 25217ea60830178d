name: ball_turntable
description: >
  Ball rolling without slipping on an inclined turntable (Section 2.9, Figure 2.18)
  turning at Omega about its spindle k; Omega = 0 is the fixed incline of 2.9.1.
  Axes: i uphill, j across, k into the plane; the ball's
  orientation is z-x-z Euler angles about (i, j, k), so omega is (2.263) in these
  axes and |omega|**2 = psi_dot**2 + phi_dot**2 + theta_dot**2 + 2 psi_dot theta_dot cos(phi).
  Rolling (2.241): r_G_dot + a omega x k = Omega k x r_G. Closed forms: (2.237),
  constant polar spin and (2.239)-(2.240) on the incline; on the level turntable
  a circle about c0 (2.247) with period 2 pi (1 + mu)/(mu Omega) (2.246).
  Inclined and turning, (2.245) is linear: with w = mu Omega/(1 + mu) and
  vd = g sin(eps)/(mu Omega), r_G_dot = w k x (r_G - c0 + vd t j) (2.248), whose
  solution is a circle of radius |r_G(0) - c0 + vd/w i| about the point
  c0 - vd/w i - vd t j, which drifts across the slope in -j at speed vd.
  The Euler angles are singular at phi = 0 or pi; the runs stay near phi = pi/2.
parameters:
  m: {value: 1.0, units: kg, description: ball mass}
  a: {value: 0.1, units: m, description: ball radius}
  mu: {value: 0.6666666666666666, description: "J = mu m a**2 (2/3: the hollow ball of Example 2.22)"}
  g: {value: 9.81, units: m/s^2}
  eps: {value: 0.05, units: rad, description: incline angle}
  Omega: {value: 0.0, units: rad/s, description: turntable angular velocity about k}
coordinates: [x, y, psi, phi, theta]
kinetic: >
  m/2*(x_dot**2 + y_dot**2)
  + mu*m*a**2/2*(psi_dot**2 + phi_dot**2 + theta_dot**2 + 2*psi_dot*theta_dot*cos(phi))
potential: m*g*sin(eps)*x          # gravity g k_hat with k_hat = cos(eps) k - sin(eps) i
constraints:                       # (2.241) with omega = (2.263) in (i, j, k)
  roll_i: {nonholonomic: x_dot + a*(phi_dot*sin(psi) - theta_dot*sin(phi)*cos(psi)) + Omega*y}
  roll_j: {nonholonomic: y_dot - a*(theta_dot*sin(phi)*sin(psi) + phi_dot*cos(psi)) - Omega*x}
outputs:
  omega_i: theta_dot*sin(phi)*sin(psi) + phi_dot*cos(psi)
  omega_j: phi_dot*sin(psi) - theta_dot*sin(phi)*cos(psi)
  omega_k: psi_dot + theta_dot*cos(phi)
  # energy function in the turntable frame, m/2 |r_G_dot - Omega x r_G|**2 + J/2 |omega - Omega k|**2
  # - m/2 Omega**2 |r_G|**2 (up to a constant): with eps = 0 the constraint (2.241) does not
  # depend on time in that frame, so it is conserved (ball_slipping.yaml: it decreases)
  turntable_energy: >
    m/2*((x_dot + Omega*y)**2 + (y_dot - Omega*x)**2 - Omega**2*(x**2 + y**2))
    + mu*m*a**2/2*(psi_dot**2 + phi_dot**2 + theta_dot**2 + 2*psi_dot*theta_dot*cos(phi)
    - 2*Omega*(psi_dot + theta_dot*cos(phi)))
checks:
  let:
    w: mu*Omega/(1 + mu)             # orbital angular speed (2.245)
    vd: g*sin(eps)/(mu*Omega)        # drift speed of the centre (2.248)
  agree_forms: [multipliers, minimal]
  runs:
    - name: incline, rolling down and across with polar spin
      t_end: 1
      samples: 101
      # psi = 0, phi = pi/2: omega = (phi_dot, -theta_dot, psi_dot); x_dot = a theta_dot, y_dot = a phi_dot
      initial: {phi: pi/2, theta_dot: 2, phi_dot: 0.5, psi_dot: 1.5, x_dot: 0.2, y_dot: 0.05}
      expect:
        x_dot: -g*sin(eps)*t/(1 + mu) + 0.2                                     # (2.237)
        y_dot: 0.05
        x: -g*sin(eps)*t**2/(2*(1 + mu)) + 0.2*t
        omega_k: 1.5                                                             # constant polar spin
        omega_i: y_dot/a                                                         # (2.239)
        omega_j: (g*sin(eps)*t/(1 + mu) - 0.2)/a                                 # (2.240)
      conserved: {energy: 1e-9}
    - name: level turntable (Example 2.22)
      plot: [[x, y]]                         # the mass centre's path (Figures 2.19-2.22)
      t_end: 15.707963267948966          # one period, 5 pi
      samples: 201
      parameters: {eps: 0, Omega: 1, a: 0.025}
      initial: {x: 1, phi: pi/2, y_dot: 1}     # r_G(0) = i, r_G_dot(0) = j, hence phi_dot = theta_dot = 0
      expect:
        x: -1.5 + 2.5*cos(mu*Omega/(1 + mu)*t)            # centre c0 = -1.5 i (2.247), radius 2.5
        y: 2.5*sin(mu*Omega/(1 + mu)*t)
        sqrt((x + 1.5)**2 + y**2): 2.5
        omega_k: 0                                          # constant polar spin
      conserved: {omega_k: 1e-9, turntable_energy: 1e-9}
    - name: inclined turntable (Example 2.23)
      plot: [[x, y]]                         # the mass centre's path (Figures 2.19-2.22)
      t_end: 157.07963267948966          # 50 pi
      samples: 1001
      parameters: {eps: 0.005, Omega: 1, a: 0.025}
      initial: {x: 1, phi: pi/2, y_dot: 1}     # as Example 2.22: c0 = -1.5 i, omega(0) = 0
      # r_G(0) - c0 = 2.5 i = i/w, so the radius is (1 + vd)/w = 2.68 and the circle's
      # centre starts at 1 - (1 + vd)/w = -1.68 (not c0: the offset vd/w = 0.18 m downhill)
      expect:       # position tolerances 5e-8 over 50 pi s and 14 m: the minimal form, which
                    # integrates x, y from the wound-up Euler angles, reaches 1.3e-8 (multipliers 2e-13)
        x: {value: 1 - (1 + vd)/w + (1 + vd)/w*cos(w*t), tol: 5e-8}
        y: {value: -vd*t + (1 + vd)/w*sin(w*t), tol: 5e-8}
        sqrt((x - 1 + (1 + vd)/w)**2 + (y + vd*t)**2): {value: (1 + vd)/w, tol: 5e-8}
        x_dot: -w*(y + vd*t)                   # (2.248) about the drifting centre c0 - vd t j
        y_dot: w*(x + 1.5)
        omega_k: 0                             # constant polar spin (2.250)
        # (2.252) with c0 = -1.5 i; |omega| reaches 519 rad/s as the ball drifts 11.6 m
        # across, so 1e-6 is 1.9e-9 relative (measured 2.3e-7)
        omega_i: {value: -Omega*(x - 1.5*mu)/(a*(1 + mu)), tol: 1e-6}
        omega_j: {value: (g*sin(eps)*t - Omega*y)/(a*(1 + mu)), tol: 1e-6}
      conserved: {omega_k: 3e-9}              # measured 7.5e-10, 1.4e-12 of |omega|
      # theta winds up to 4e4 rad: the forms' q differ by 1.1e-5 there (2.7e-10 relative)
      # and by 1.3e-8 in x and y
      agree_tol: 3e-5
