name: serial_arm_6dof
description: >
  The PUMA 560, a spatial arm of six revolute joints with link offsets, in joint
  coordinates q1..q6. Kinematics: the standard Denavit-Hartenberg parameters of the
  PUMA 560 (Paul's twist signs, as in Corke and Armstrong-Helouvry 1994, "A search for
  consensus among model parameters reported for the PUMA 560 robot"): a2 = 0.4318 m,
  a3 = 0.0203 m, d3 = 0.15005 m, d4 = 0.4318 m, alpha = 90, 0, -90, 90, -90, 0 degrees.
  Link i's frame is link i-1's turned by q_i about its z axis, moved d_i along that
  axis and a_i along the new x axis, then twisted by alpha_i about x (Rz Tz Tx Rx);
  the base z axis, joint 1's, points up. The last twist alpha6 is 0, not 90 degrees:
  the inertia of link 6 is tabulated in the frame whose z axis is joint 6's.
  Inertial parameters: the masses, mass-centre offsets and inertias about the mass
  centre of Armstrong, Khatib and Burdick (1986), "The explicit dynamic model and
  inertial parameters of the PUMA 560 arm", as transcribed in their modified-DH frames
  by Corke's Robotics Toolbox (mdl_puma560akb) and carried here into the standard-DH
  frames above by the constant transform between the two frames of each link (the two
  chains coincide for q_AKB = q + (pi, pi, pi, 0, 0, 0)). Where this differs from
  Corke's own standard-DH table (mdl_puma560): link 3's inertia about y is 0.066, as
  AKB give it about their z axis, not 0.086 (0.066 + 0.0125 < 0.086 would break the
  triangle inequality, so 0.086 cannot be a real body's); link 3's centre offset is
  -0.014 m as AKB give it, not -0.0141; link 4's mass centre is 19 mm from the wrist
  centre towards the elbow as AKB's -0.019 m along their joint-4 axis says, which is
  -0.019 in y4 here where Corke's table has +0.019. AKB did not measure link 1's mass
  and give only its inertia about joint 1's axis, 0.35 kg m^2; with its mass centre on
  that fixed axis at the origin neither its mass nor its other two moments enter the
  equations, so m1 = 1 kg and the moments 0.175 kg m^2 are placeholders that make it
  a real body (the test checks the equations do not depend on them). AKB's wrist length
  is 0.4331 m against the 0.4318 m above; the motor rotors' inertias and the friction
  are left out: this is the rigid links alone. The joint torques tau1..tau6 are
  run-time inputs, zero unless a run sets them. With them zero the energy is
  conserved, and since gravity acts along joint 1's axis, which is fixed, so is the
  angular momentum about it, the momentum p_q1 of the cyclic coordinate q1; a torque
  tau1 changes it at the rate tau1.
parameters:
  g: {value: 9.81, units: m/s^2, description: "gravitational acceleration, along -z of the base"}
  a2: {value: 0.4318, units: m, description: "upper-arm length, DH a2 (Corke and Armstrong-Helouvry 1994)"}
  a3: {value: 0.0203, units: m, description: "elbow offset, DH a3 (Corke and Armstrong-Helouvry 1994)"}
  d3: {value: 0.15005, units: m, description: "shoulder offset, DH d3 (Corke and Armstrong-Helouvry 1994)"}
  d4: {value: 0.4318, units: m, description: "forearm length, DH d4 (Corke and Armstrong-Helouvry 1994)"}
  m1: {value: 1.0, units: kg, description: "link 1 mass: not measured by AKB 1986; a placeholder that does not enter the equations"}
  m2: {value: 17.4, units: kg, description: "link 2 mass (AKB 1986)"}
  m3: {value: 4.8, units: kg, description: "link 3 mass (AKB 1986)"}
  m4: {value: 0.82, units: kg, description: "link 4 mass (AKB 1986)"}
  m5: {value: 0.34, units: kg, description: "link 5 mass (AKB 1986)"}
  m6: {value: 0.09, units: kg, description: "link 6 mass (AKB 1986)"}
  r2x: {value: -0.3638, units: m, description: "link 2 mass centre in frame 2: AKB's 0.068 m less a2"}
  r2y: {value: 0.006, units: m, description: "link 2 mass centre in frame 2 (AKB 1986)"}
  r2z: {value: 0.2275, units: m, description: "link 2 mass centre in frame 2: AKB's -0.016 m plus their 0.2435 m offset of frame 2"}
  r3x: {value: -0.0203, units: m, description: "link 3 mass centre in frame 3: minus (AKB's 0 along their x3 plus a3)"}
  r3y: {value: -0.014, units: m, description: "link 3 mass centre in frame 3: minus AKB's 0.014 m along their z3"}
  r3z: {value: 0.070, units: m, description: "link 3 mass centre in frame 3: minus AKB's -0.070 m along their y3"}
  r4y: {value: -0.019, units: m, description: "link 4 mass centre in frame 4, along joint 4's axis: AKB's -0.019 m along their z4"}
  r6z: {value: 0.032, units: m, description: "link 6 mass centre in frame 6, along joint 6's axis (AKB 1986)"}
  I1: {value: 0.35, units: kg m^2, description: "link 1 inertia about joint 1's axis (AKB 1986)"}
  I1o: {value: 0.175, units: kg m^2, description: "link 1's other two moments: not given by AKB; placeholders (I1/2, a thin disc) that do not enter the equations"}
  I2x: {value: 0.130, units: kg m^2, description: "link 2 inertia about its mass centre, frame-2 axes (AKB 1986)"}
  I2y: {value: 0.524, units: kg m^2}
  I2z: {value: 0.539, units: kg m^2}
  I3x: {value: 0.066, units: kg m^2, description: "link 3, frame-3 axes (AKB 1986: their x, z, y)"}
  I3y: {value: 0.066, units: kg m^2}
  I3z: {value: 0.0125, units: kg m^2}
  I4x: {value: 1.8e-3, units: kg m^2, description: "link 4, frame-4 axes (AKB 1986: their x, z, y)"}
  I4y: {value: 1.3e-3, units: kg m^2}
  I4z: {value: 1.8e-3, units: kg m^2}
  I5x: {value: 0.3e-3, units: kg m^2, description: "link 5, frame-5 axes (AKB 1986: their x, z, y)"}
  I5y: {value: 0.4e-3, units: kg m^2}
  I5z: {value: 0.3e-3, units: kg m^2}
  I6x: {value: 0.15e-3, units: kg m^2, description: "link 6, frame-6 axes (AKB 1986)"}
  I6y: {value: 0.15e-3, units: kg m^2}
  I6z: {value: 0.04e-3, units: kg m^2}
  T0: {value: 2.0, units: N m, description: "base torque of a check"}
coordinates: [{q1: {units: rad}}, {q2: {units: rad}}, {q3: {units: rad}}, {q4: {units: rad}}, {q5: {units: rad}}, {q6: {units: rad}}]
inputs:
  tau1: {channel: true}
  tau2: {channel: true}
  tau3: {channel: true}
  tau4: {channel: true}
  tau5: {channel: true}
  tau6: {channel: true}
forces: {q1: tau1, q2: tau2, q3: tau3, q4: tau4, q5: tau5, q6: tau6}
gravity: [0, 0, -g]
joints:                         # Rz(q_i) Tz(d_i): joint i turns the frame of link i-1
  joint1: {revolute: z, parent: world, angle: q1}
  joint2: {revolute: z, parent: link1, angle: q2}
  joint3: {revolute: z, parent: link2, angle: q3, origin: [0, 0, d3]}
  joint4: {revolute: z, parent: link3, angle: q4, origin: [0, 0, d4]}
  joint5: {revolute: z, parent: link4, angle: q5}
  joint6: {revolute: z, parent: link5, angle: q6}   # alpha6 = 0, a6 = 0: link 6's frame
frames:                         # Tx(a_i) Rx(alpha_i): the link's offset and twist
  link1: {parent: joint1, rotation: {axis: x, angle: pi/2}}
  link2: {parent: joint2, origin: [a2, 0, 0]}
  link3: {parent: joint3, rotation: {axis: x, angle: -pi/2}, origin: [a3, 0, 0]}
  link4: {parent: joint4, rotation: {axis: x, angle: pi/2}}
  link5: {parent: joint5, rotation: {axis: x, angle: -pi/2}}
bodies:                         # mass centres and inertias about them in the link's axes
  link1: {frame: link1, mass: m1, centre: [0, 0, 0], inertia: [I1o, I1, I1o]}
  link2: {frame: link2, mass: m2, centre: [r2x, r2y, r2z], inertia: [I2x, I2y, I2z]}
  link3: {frame: link3, mass: m3, centre: [r3x, r3y, r3z], inertia: [I3x, I3y, I3z]}
  link4: {frame: link4, mass: m4, centre: [0, r4y, 0], inertia: [I4x, I4y, I4z]}
  link5: {frame: link5, mass: m5, centre: [0, 0, 0], inertia: [I5x, I5y, I5z]}
  link6: {frame: joint6, mass: m6, centre: [0, 0, r6z], inertia: [I6x, I6y, I6z]}
outputs:
  base_momentum: {value: p_q1, units: N m s}    # angular momentum about joint 1's vertical axis
checks:
  runs:
    - name: free swing from a generic pose
      t_end: 3
      samples: 301
      initial: {q1: 0.3, q2: -0.8, q3: 1.2, q4: 0.5, q5: -0.7, q6: 0.9,
                q1_dot: 0.5, q2_dot: -0.4, q3_dot: 0.6, q4_dot: 1.0, q5_dot: -1.2, q6_dot: 2.0}
      conserved: {energy: 3e-9, base_momentum: 1e-9}   # measured 9.7e-10 and 2.4e-10 (rtol 1e-10)
    - name: constant torque at the base from rest
      t_end: 2
      samples: 201
      inputs: {tau1: T0}
      initial: {q2: 0.4, q3: -0.3, q5: 0.6}
      expect:
        base_momentum: {value: T0*t, tol: 1e-9}   # d(p_q1)/dt = tau1 from rest; measured 1.8e-10
