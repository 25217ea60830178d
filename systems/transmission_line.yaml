name: transmission_line
description: >
  Lumped mass-spring transmission line of Example 2.20 (Figure 2.9): a driven
  mass q[0] and n further masses, springs of stiffness k between neighbours
  and from the last mass to the wall, (2.191)-(2.193). Under a unit step
  force the driving-point admittance F/q_dot is +sqrt(k*m) = 80 until the
  wave returns from the far end (round trip 2n/sqrt(k/m) = 50 s), then -80.
parameters:
  n: {value: 500, integer: true, description: masses after the driven one}
  k: {value: 1600.0, units: N/m, description: spring stiffness}
  m: {value: 4.0, units: kg, description: lumped mass}
coordinates: ["q[0..n]"]
inputs:
  F: {channel: true}
kinetic: sum(m/2*q_dot[i]**2, i, 0, n)
potential: sum(k/2*(q[i] - q[i-1])**2, i, 1, n) + k/2*q[n]**2
forces:
  q[0]: F
outputs:
  v0: q_dot[0]
checks:
  # Tolerances (docs/systems.md): before the reflection the lumped line differs
  # from the continuous one by the Bessel tail of a semi-infinite chain,
  # |F/q_dot - 80| <= 80 sqrt(2/pi) (2 sqrt(k/m) t)**(-3/2) = 0.023 at t = 5.
  # After it, the reflected front has crossed 2(n+1) masses and trails a
  # dispersive ripple that shrinks as the line is refined (tests/test_transmission_line.py).
  runs:
    - name: unit step force
      t_end: 100
      samples: 2001
      inputs: {F: 1}
      expect:
        F/q_dot[0]: {value: 80, from: 5, to: 45, tol: 0.03}
        -F/q_dot[0]: {value: 80, from: 75, to: 95, tol: 2.4}
