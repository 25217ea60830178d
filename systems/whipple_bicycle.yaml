name: whipple_bicycle
description: >
  The Whipple bicycle with the benchmark parameters of Meijaard, Papadopoulos, Ruina and
  Schwab (2007, Proc. R. Soc. A 463, "Linearized dynamics equations for the balance and
  steer of a bicycle: a benchmark and review", Table 1): a rear frame B with its rider, a
  front fork and handlebar H, and two knife-edge wheels R and F rolling without slipping on
  level ground. Axes as in the paper: x forward, y to the right, z down; in the reference
  configuration (upright, straight ahead) every frame's axes are the inertial ones.
  Coordinates: the rear contact point (x, y), the yaw psi, the roll phi, the pitch theta of
  the rear frame (fixed by the front wheel's contact, solved by Newton's method where a
  state gives only phi and delta), the steer delta about the steer axis, and the wheels'
  rotations thR, thF relative to the frames that carry them. eomgen forms both wheels'
  contacts: the rear wheel's height holds by the choice of coordinates, so the constraints
  are the two no-slip rows of each wheel and the front wheel's height. The forward speed
  is v = -rR*thR_dot (a wheel turning about +y rolls backwards in these axes).
parameters:
  w: {value: 1.02, units: m, description: wheel base}
  c: {value: 0.08, units: m, description: trail}
  lam: {value: 0.3141592653589793, units: rad, description: steer axis tilt (pi/10)}
  g: {value: 9.81, units: m/s^2, description: gravitational acceleration}
  v: {value: 5.0, units: m/s, description: "forward speed of the runs (the first run is upright at v)"}
  rR: {value: 0.3, units: m, description: rear wheel radius}
  mR: {value: 2.0, units: kg, description: rear wheel mass}
  IRxx: {value: 0.0603, units: kg m^2, description: rear wheel diametral inertia}
  IRyy: {value: 0.12, units: kg m^2, description: rear wheel polar inertia}
  xB: {value: 0.3, units: m, description: "rear body mass centre, forward of the rear contact"}
  zB: {value: -0.9, units: m, description: rear body mass centre height (z down)}
  mB: {value: 85.0, units: kg, description: rear body and rider mass}
  IBxx: {value: 9.2, units: kg m^2, description: rear body inertia about its mass centre}
  IByy: {value: 11.0, units: kg m^2, description: rear body inertia}
  IBzz: {value: 2.8, units: kg m^2, description: rear body inertia}
  IBxz: {value: 2.4, units: kg m^2, description: rear body product of inertia}
  xH: {value: 0.9, units: m, description: "front assembly mass centre, forward of the rear contact"}
  zH: {value: -0.7, units: m, description: front assembly mass centre height (z down)}
  mH: {value: 4.0, units: kg, description: front fork and handlebar mass}
  IHxx: {value: 0.05892, units: kg m^2, description: front assembly inertia about its mass centre}
  IHyy: {value: 0.06, units: kg m^2, description: front assembly inertia}
  IHzz: {value: 0.00708, units: kg m^2, description: front assembly inertia}
  IHxz: {value: -0.00756, units: kg m^2, description: front assembly product of inertia}
  rF: {value: 0.35, units: m, description: front wheel radius}
  mF: {value: 3.0, units: kg, description: front wheel mass}
  IFxx: {value: 0.1405, units: kg m^2, description: front wheel diametral inertia}
  IFyy: {value: 0.28, units: kg m^2, description: front wheel polar inertia}
coordinates:
  - {x: {units: m}}
  - {y: {units: m}}
  - {psi: {units: rad}}
  - {phi: {units: rad}}
  - {theta: {units: rad}}
  - {delta: {units: rad}}
  - {thR: {units: rad}}
  - {thF: {units: rad}}
independent_speeds: [phi_dot, delta_dot, thR_dot]   # roll, steer and the rear wheel's rate
elimination: numeric   # A_d is 5 x 5 and couples both wheels: solved in the emitted code
inputs:
  T_phi: {channel: true}     # lean torque on the rear frame, N m
  T_delta: {channel: true}   # steer torque between the rear frame and the fork, N m
forces:
  phi: T_phi
  delta: T_delta
gravity: [0, 0, g]
frames:
  lean: {parent: world, rotation: {sequence: zx, angles: [psi, phi]}, origin: [x, y, 0]}
  rear: {parent: lean, rotation: {axis: y, angle: theta}, origin: [0, 0, -rR]}  # at the rear hub
  rear_wheel: {parent: rear, rotation: {axis: y, angle: thR}}
  head: {parent: rear, rotation: {axis: y, angle: lam}, origin: [w + c, 0, rR]}  # z: steer axis
  fork: {parent: head, rotation: {axis: z, angle: delta}}   # origin: the steer axis on the ground
  front: {parent: fork, rotation: {axis: y, angle: -lam}}   # the front assembly's upright axes
  front_wheel: {parent: front, rotation: {axis: y, angle: thF}, origin: [-c, 0, -rF]}
bodies:
  rear_wheel: {frame: rear_wheel, mass: mR, inertia: [IRxx, IRyy, IRxx]}
  rear_body:
    frame: rear
    mass: mB
    centre: [xB, 0, zB + rR]
    inertia: [[IBxx, 0, IBxz], [0, IByy, 0], [IBxz, 0, IBzz]]
  front_assembly:
    frame: front
    mass: mH
    centre: [xH - w - c, 0, zH]
    inertia: [[IHxx, 0, IHxz], [0, IHyy, 0], [IHxz, 0, IHzz]]
  front_wheel: {frame: front_wheel, mass: mF, inertia: [IFxx, IFyy, IFxx]}
wheels:
  rear: {frame: rear_wheel, axle: y, radius: rR}
  front: {frame: front_wheel, axle: y, radius: rF}
outputs:
  speed: {value: -rR*thR_dot, units: m/s}   # forward speed of the rear hub
checks:
  agree_forms: [multipliers, minimal]
  runs:
    - name: upright straight running at v (the linearisation point)
      t_end: 1
      samples: 101
      initial: {thR_dot: -v/rR}
      expect:
        phi: {value: 0, tol: 1e-12}
        delta: {value: 0, tol: 1e-12}
        speed: {value: v, tol: 1e-12}
      conserved: {energy: 1e-10}
    - name: a roll kick at v = 5 m/s decays (between the weave and capsize speeds)
      t_end: 5
      samples: 501
      initial: {thR_dot: -v/rR, phi_dot: 0.5}
      bounded:                      # the front contact does not drift: measured below 1e-12
        abs(position_front_contact): 1e-9
      conserved: {energy: 1e-8}     # measured 5.4e-9 at rtol 1e-10 (the castor mode is fast)
