name: ball_slipping
description: >
  Ball on an inclined turntable with a force-generating contact instead of the
  rolling constraint (Section 2.9.2, Example 2.24). Axes, coordinates and
  Euler angles are those of ball_turntable.yaml (i uphill, j across, k into
  the plane; omega is (2.263)). The contact force (2.256) F_r = -Cs s - m g cos(eps) k
  acts at the material contact point P, position r_G + a k, velocity
  v_P = r_G_dot + a omega x k; its generalized forces are Q_j = F_r . dv_P/dq_dot_j,
  written out below (the normal part does no work: v_P has no k component).
  The slip (2.255) is s = (v_P - Omega x r_G)/D. Its denominator, the speed
  |r_G_dot - Omega x r_G| of G over the surface below it, is exactly 0 at
  t = 0 for the examples' initial motion and once per orbit of the rolling
  solution, so D is regularised to sqrt(|r_G_dot - Omega x r_G|**2 + v0**2)
  with v0 = 1 mm/s; in the limit Cs -> infinity rolling (2.241) is enforced
  for any v0 > 0. In the turntable frame (eps = 0) the energy function
  h = m/2 |r_G_dot - Omega x r_G|**2 + J/2 |omega - Omega k|**2 - m/2 Omega**2 |r_G|**2
  changes at the rate F_r . (v_P - Omega x r_G) = -Cs |v_P - Omega x r_G|**2/D <= 0.
  For any contact force at P, r_G_dot - mu a omega x k + g sin(eps) t i is
  constant (r_G_dot - mu a omega x k = -H x k/(m a), H the angular momentum
  about the contact point), and so is omega_k.
parameters:
  m: {value: 0.05, units: kg, description: ball mass}
  a: {value: 0.025, units: m, description: ball radius}
  mu: {value: 0.6666666666666666, description: "J = mu m a**2 (2/3: hollow ball)"}
  g: {value: 9.81, units: m/s^2}
  eps: {value: 0.0, units: rad, description: incline angle}
  Omega: {value: 1.0, units: rad/s, description: turntable angular velocity about k}
  Cs: {value: 200.0, units: N, description: slip stiffness (2.256)}
  v0: {value: 0.001, units: m/s, description: regularisation of the slip denominator}
coordinates: [x, y, psi, phi, theta]
kinetic: >
  m/2*(x_dot**2 + y_dot**2)
  + mu*m*a**2/2*(psi_dot**2 + phi_dot**2 + theta_dot**2 + 2*psi_dot*theta_dot*cos(phi))
potential: m*g*sin(eps)*x          # gravity g k_hat with k_hat = cos(eps) k - sin(eps) i
# v_P = (x_dot + a omega_j, y_dot - a omega_i); slip numerators N_i = x_dot + a omega_j + Omega y,
# N_j = y_dot - a omega_i - Omega x; F_i = -Cs N_i/D, F_j = -Cs N_j/D. With (2.263),
# dv_P/dphi_dot = a (sin psi, -cos psi), dv_P/dtheta_dot = -a sin(phi) (cos psi, sin psi),
# dv_P/dpsi_dot = 0, and N_i sin psi - N_j cos psi, N_i cos psi + N_j sin psi simplify to the
# brackets below.
forces:
  x: -Cs*(x_dot + a*(phi_dot*sin(psi) - theta_dot*sin(phi)*cos(psi)) + Omega*y)
     /sqrt((x_dot + Omega*y)**2 + (y_dot - Omega*x)**2 + v0**2)
  y: -Cs*(y_dot - a*(theta_dot*sin(phi)*sin(psi) + phi_dot*cos(psi)) - Omega*x)
     /sqrt((x_dot + Omega*y)**2 + (y_dot - Omega*x)**2 + v0**2)
  phi: -Cs*a*((x_dot + Omega*y)*sin(psi) - (y_dot - Omega*x)*cos(psi) + a*phi_dot)
       /sqrt((x_dot + Omega*y)**2 + (y_dot - Omega*x)**2 + v0**2)
  theta: Cs*a*sin(phi)*((x_dot + Omega*y)*cos(psi) + (y_dot - Omega*x)*sin(psi) - a*theta_dot*sin(phi))
         /sqrt((x_dot + Omega*y)**2 + (y_dot - Omega*x)**2 + v0**2)
outputs:
  omega_i: theta_dot*sin(phi)*sin(psi) + phi_dot*cos(psi)
  omega_j: phi_dot*sin(psi) - theta_dot*sin(phi)*cos(psi)
  omega_k: psi_dot + theta_dot*cos(phi)
  slip: >
    sqrt((x_dot + a*(phi_dot*sin(psi) - theta_dot*sin(phi)*cos(psi)) + Omega*y)**2
    + (y_dot - a*(theta_dot*sin(phi)*sin(psi) + phi_dot*cos(psi)) - Omega*x)**2)
    /sqrt((x_dot + Omega*y)**2 + (y_dot - Omega*x)**2 + v0**2)
  turntable_energy: >
    m/2*((x_dot + Omega*y)**2 + (y_dot - Omega*x)**2 - Omega**2*(x**2 + y**2))
    + mu*m*a**2/2*(psi_dot**2 + phi_dot**2 + theta_dot**2 + 2*psi_dot*theta_dot*cos(phi)
    - 2*Omega*(psi_dot + theta_dot*cos(phi)))
checks:
  let:
    w: mu*Omega/(1 + mu)              # orbital angular speed of the rolling ball (2.245)
    # distance from the rolling solution of Example 2.22 at the same time
    off_circle: sqrt((x + 1.5 - 2.5*cos(w*t))**2 + (y - 2.5*sin(w*t))**2)
    vd: g*sin(eps)/(mu*Omega)         # drift speed of the rolling ball (2.248)
    # distance from the rolling solution of Example 2.23 (see ball_turntable.yaml)
    off_trochoid: >
      sqrt((x - 1 + (1 + vd)/w*(1 - cos(w*t)))**2 + (y + vd*t - (1 + vd)/w*sin(w*t))**2)
  # Tolerances: the slip identity holds up to rounding (slip is 1e-4 to 3e-3). The LSODA run
  # reaches about 1e-6 in the states (against DOP853 at rtol 1e-12, LSODA's global error is
  # 1e-6 m where DOP853's is 7e-12 m; docs/spec.md#runs). With Cs = 10 on the level turntable
  # phi comes within 0.085 rad of the Euler-angle singularity, and DOP853 holds omega_k to
  # 3e-8 there against 3e-10 with Cs = 200.
  runs:
    - name: level turntable, Cs = 200 (Figure 2.21a)
      plot: [[x, y]]                         # the mass centre's path (Figures 2.19-2.22)
      t_end: 78.53981633974483        # 25 pi: five orbits of the rolling ball
      samples: 1001
      method: LSODA                   # relaxes in ~ m |v|/Cs: DOP853 needs ~55 s, LSODA ~5 s
      initial: {x: 1, phi: pi/2, y_dot: 1}      # omega(0) = 0
      expect:
        off_circle: {value: 0, tol: 6.5e-3}     # measured 6.011e-3 = 1.202/Cs (docs/systems.md)
        y_dot + mu*a*omega_i: {value: 1, tol: 1e-6}          # measured 3.5e-7
        x_dot - mu*a*omega_j: {value: 0, tol: 1e-6}          # measured 5.8e-8
        slip: {value: m*sqrt(x_ddot**2 + y_ddot**2)/Cs, tol: 1e-15}   # (2.256) in (2.229)
      conserved: {omega_k: 5e-6}                # measured 1.5e-6; |omega| reaches 120 rad/s
      decreasing: {turntable_energy: 1e-12}     # measured: no rise at all
    - name: level turntable, Cs = 10 (Figure 2.21b)
      plot: [[x, y]]                         # the mass centre's path (Figures 2.19-2.22)
      t_end: 78.53981633974483
      samples: 1001
      parameters: {Cs: 10}
      initial: {x: 1, phi: pi/2, y_dot: 1}
      expect:
        off_circle: {value: 0, tol: 0.13}       # measured 0.1245 = 1.245/Cs
        y_dot + mu*a*omega_i: {value: 1, tol: 2e-8}          # measured 5.1e-9
        x_dot - mu*a*omega_j: {value: 0, tol: 2e-8}          # measured 1.1e-9
        slip: {value: m*sqrt(x_ddot**2 + y_ddot**2)/Cs, tol: 1e-15}
      conserved: {omega_k: 1e-7}                # measured 3.3e-8
      decreasing: {turntable_energy: 1e-12}
    - name: inclined turntable, Cs = 10 (Figure 2.22)
      plot: [[x, y]]                         # the mass centre's path (Figures 2.19-2.22)
      t_end: 157.07963267948966       # 50 pi
      samples: 1001
      parameters: {Cs: 10, eps: 0.005}
      initial: {x: 1, phi: pi/2, y_dot: 1}
      expect:
        # drifts across with the rolling ball (y(50 pi) = -11.59 against -11.56) but creeps
        # uphill, more each orbit as the surface speed under it grows: 1.01 m at the end
        off_trochoid: {value: 0, tol: 1.1}
        y_dot + mu*a*omega_i: {value: 1, tol: 1e-8}                  # measured 8.3e-10
        x_dot - mu*a*omega_j + g*sin(eps)*t: {value: 0, tol: 1e-8}   # measured 3.8e-9
        slip: {value: m*sqrt((x_ddot + g*sin(eps))**2 + y_ddot**2)/Cs, tol: 1e-15}
      conserved: {omega_k: 1e-8}                # measured 3.5e-9
