name: disc_roll_spin_eliminated
description: >
  The rolling disc of systems/rolling_disc.yaml with the mass centre's horizontal speeds
  x_dot, y_dot and the yaw rate psi_dot kept in the minimal form, and the fall speed z_dot,
  the roll rate phi_dot and the spin rate theta_dot eliminated. Their columns A_d are block
  lower triangular and not block diagonal, like the front wheel's rows of a bicycle: the two
  rolling rows give phi_dot and theta_dot together (a full 2 x 2 block, det R**2 sin(phi),
  which varies with the state and vanishes only with the disc flat), and the contact row
  then gives z_dot from phi_dot (det 1).
parameters:
  m: {value: 1.0, units: kg, description: disc mass}
  R: {value: 0.025, units: m, description: disc radius}
  g: {value: 9.81, units: m/s^2, description: gravitational acceleration}
  phi0: {value: 2.356194490192345, units: rad, description: steady roll angle of the runs (3 pi/4)}
  rC: {value: 2.0, units: m, description: steady radius of the contact point's circle (runs)}
coordinates: [{x: {units: m}}, {y: {units: m}}, {z: {units: m}}, {psi: {units: rad}}, {phi: {units: rad}}, {theta: {units: rad}}]
independent_speeds: [x_dot, y_dot, psi_dot]
gravity: [0, 0, g]
bodies:
  disc:
    mass: m
    position: [x, y, z]
    inertia: [m*R**2/4, m*R**2/4, m*R**2/2]
    orientation: {sequence: zxz, angles: [psi, phi, theta]}
constraints:   # declared rolling rows first, so the contact row is not the first row of A_d
  roll_x: {nonholonomic: x_dot - R*(psi_dot*cos(psi)*cos(phi) - phi_dot*sin(psi)*sin(phi) + theta_dot*cos(psi))}
  roll_y: {nonholonomic: y_dot - R*(psi_dot*sin(psi)*cos(phi) + phi_dot*cos(psi)*sin(phi) + theta_dot*sin(psi))}
  contact: {holonomic: z + R*sin(phi)}
checks:
  let:
    psi0: sqrt(-4*g*cos(phi0)/(sin(phi0)*(6*rC + 5*R*cos(phi0))))   # steady yaw rate (2.280)
    theta0: rC/R*psi0                                                # (2.279)
    speed0: R*(psi0*cos(phi0) + theta0)   # of the mass centre, along (cos(psi), sin(psi))
  agree_forms: [multipliers, minimal]
  agree_tol: 1e-9   # theta reaches 175 rad: 6e-12 relative
  runs:
    - name: steady rolling in a circle, from psi = 0.4
      t_end: 1.2
      samples: 121
      initial: {z: -R*sin(phi0), phi: phi0, psi: 0.4, psi_dot: psi0, x_dot: speed0*cos(0.4), y_dot: speed0*sin(0.4)}
      expect:
        theta_dot: {value: theta0, tol: 1e-7}   # theta0 = 145 rad/s: 7e-10 relative
        phi: {value: phi0, tol: 1e-8}
      conserved: {energy: 1e-9}
      bounded:
        abs(position_contact): 1e-9
        abs(residual_roll_x): 1e-9
        abs(residual_roll_y): 1e-9
    - name: kicked to wobble
      t_end: 0.8
      samples: 81
      initial:
        z: -R*sin(phi0)
        phi: phi0
        psi: 0.4
        psi_dot: psi0
        x_dot: speed0*cos(0.4) + 0.01
        y_dot: speed0*sin(0.4) + 0.02
      conserved: {energy: 1e-9}
