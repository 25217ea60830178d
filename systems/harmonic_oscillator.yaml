name: harmonic_oscillator
description: >
  One-dimensional harmonic oscillator of Examples 2.10 and 2.14: a mass m on a
  spring k, without gravity. With q(0) = 0 and q_dot(0) = A*omega the motion is
  q = A sin(omega t), omega = sqrt(k/m), and E = T + V = A**2 k / 2.
parameters:
  m: {value: 2.0, units: kg, description: mass}
  k: {value: 8.0, units: N/m, description: spring stiffness}
  A: {value: 0.5, units: m, description: amplitude used by the checks}
coordinates: [{q: {units: m}}]
kinetic: m/2*q_dot**2
potential: k/2*q**2
outputs:
  p_q_out: p_q              # generalized momentum m q_dot (2.91)
checks:
  runs:
    - name: sine from rest position
      t_end: 20
      initial: {q: 0, q_dot: A*sqrt(k/m)}
      expect:
        q: A*sin(sqrt(k/m)*t)
        q_dot: A*sqrt(k/m)*cos(sqrt(k/m)*t)
        energy: {value: A**2*k/2, tol: 1e-9}
        p_q_out: m*A*sqrt(k/m)*cos(sqrt(k/m)*t)
    - name: stiffer spring, larger amplitude
      t_end: 10
      parameters: {k: 50, A: 2}
      initial: {q: 0, q_dot: A*sqrt(k/m)}
      expect:
        q: A*sin(sqrt(k/m)*t)
        energy: {value: A**2*k/2, tol: 1e-7}     # E = 100 J: 1e-9 relative
