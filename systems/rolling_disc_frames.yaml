name: rolling_disc_frames
description: >
  The rolling disc of systems/rolling_disc.yaml (Section 2.10) with its body on a tree
  of frames: the lean frame turns by the yaw psi and the roll phi from the inertial axes
  and has its origin at the mass centre (x, y, z), z pointing down; the disc frame spins
  by theta about the lean frame's z axis, the disc's axis. Its velocities come from the
  tree. The disc is a wheel rolling on the ground: eomgen forms its contact point, the
  constraints (2.265)-(2.267) and the contact force (2.290)-(2.292) as outputs. T, the
  constraints and the checks are those of the absolute file.
parameters:
  m: {value: 1.0, units: kg, description: disc mass}
  R: {value: 0.025, units: m, description: disc radius (Example 2.25)}
  g: {value: 9.81, units: m/s^2, description: gravitational acceleration}
  phi0: {value: 2.356194490192345, units: rad, description: steady roll angle of a check (3 pi/4)}
  rC: {value: 0.5, units: m, description: steady radius of the contact point's circle (checks)}
  kb: {value: 0.0, units: 1/s, description: "Baumgarte gains alpha = beta of the multiplier form (0: none)"}
coordinates: [{x: {units: m}}, {y: {units: m}}, {z: {units: m}}, {psi: {units: rad}}, {phi: {units: rad}}, {theta: {units: rad}}]
gravity: [0, 0, g]
frames:                     # the z-x-z sequence (2.258) as two frames: yaw and roll, then spin
  lean: {parent: world, rotation: {sequence: zx, angles: [psi, phi]}, origin: [x, y, z]}
  disc: {parent: lean, rotation: {axis: z, angle: theta}}     # spin about the disc's axis
bodies:
  disc: {frame: disc, mass: m, centre: [0, 0, 0], inertia: [m*R**2/4, m*R**2/4, m*R**2/2]}  # (2.259)
wheels:                     # a thin disc on the ground z = 0 (down is +z, along gravity): eomgen
  disc: {frame: disc, axle: z, radius: R}   # forms (2.265)-(2.267) from the geometry
baumgarte: {alpha: kb, beta: kb}   # a parameter: the emitted code is tuned through p[], not re-derived
checks:
  let:
    psi0: sqrt(-4*g*cos(phi0)/(sin(phi0)*(6*rC + 5*R*cos(phi0))))       # (2.280)
    theta0: rC/R*psi0                                                    # (2.279)
  agree_forms: [multipliers, minimal, hamilton]
  runs:
    - name: Table 2.1 case 2 (rolling in a circle)
      t_end: 2
      samples: 201
      initial: &steady
        z: -R*sin(phi0)
        phi: phi0
        psi_dot: psi0
        theta_dot: theta0
        x_dot: R*(psi0*cos(phi0) + theta0)
      expect:
        psi_dot: {value: 3.671, tol: 5e-4}          # Table 2.1, to the printed digits
        theta_dot: {value: 73.422, tol: 5e-4}
        phi: {value: phi0, tol: 1e-8}               # the steady motion stays steady
        position_disc_contact: {value: 0, tol: 1e-9}     # holonomic drift of the multiplier form
        disc_force_x: {value: m*x_ddot, tol: 1e-9}           # (2.290)
        disc_force_y: {value: m*y_ddot, tol: 1e-9}           # (2.291)
        disc_force_z: {value: m*z_ddot - m*g, tol: 1e-9}     # (2.292)
      conserved: {energy: 1e-9}
    - name: Table 2.1 case 3 (whirling, r_G = 0)
      t_end: 1
      samples: 201
      parameters: {rC: 0.0176776695296637}        # -R cos(phi0)
      initial: *steady
      expect:
        psi_dot: {value: 47.11, tol: 5e-3}
        theta_dot: {value: 33.31, tol: 5e-3}
        phi: {value: phi0, tol: 1e-8}
      conserved: {energy: 1e-9}
    - name: Table 2.1 case 4 (Euler's disc near flat)
      t_end: 0.2
      samples: 201
      parameters: {phi0: 3.1241393610698497, rC: 0.024996192378909786}    # 179 pi/180, -R cos(phi0)
      initial: *steady
      expect:
        psi_dot: {value: 299.89, tol: 5e-3}
        theta_dot: {value: 299.85, tol: 5e-3}
        phi: {value: phi0, tol: 1e-8}
      conserved: {energy: 1e-8}
    - name: kicked wobble, no stabilisation
      t_end: 5
      samples: 501
      initial: &kicked                              # case 2 with the roll rate kicked to 3 rad/s
        z: -R*sin(phi0)
        phi: phi0
        psi_dot: psi0
        theta_dot: theta0
        x_dot: R*(psi0*cos(phi0) + theta0)
        phi_dot: 3
        y_dot: 3*R*sin(phi0)
        z_dot: -3*R*cos(phi0)
      bounded:                                      # f = z + R sin(phi) integrates the velocity error
        abs(position_disc_contact): 1e-10                # measured 5.6e-12 at rtol 1e-10
        abs(residual_disc_roll_x): 1e-10
      conserved: {energy: 1e-9}
    - name: kicked wobble, Baumgarte kb = 20
      t_end: 5
      samples: 501
      parameters: {kb: 20}
      initial: *kicked
      bounded:                                      # the gains pull f back: measured 5.8e-14
        abs(position_disc_contact): 1e-12
        abs(residual_disc_roll_x): 1e-10
      conserved: {energy: 1e-9}
