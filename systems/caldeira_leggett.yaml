name: caldeira_leggett
description: >
  Harmonic oscillator in a thermal bath, the Caldeira-Leggett model of
  Example 2.19 (Figure 2.7), Lagrangian (2.184): a unit mass on a spring
  Omega**2 coupled by springs k_i = gamma**2 to n bath masses
  m_i = gamma**2 (n/(i omega_c))**2 with frequencies omega_i = i omega_c/n.
  The whole system is conservative, yet until the bath's recurrence time
  2 pi n/omega_c its impulse response follows the damped model (2.190),
  q_ddot + c q_dot + Omega**2 q = 0 with c = n pi gamma**2/(2 omega_c).
parameters:
  n: {value: 250, integer: true, description: bath oscillators}
  Omega: {value: 1.0, units: rad/s, description: primary oscillator frequency}
  gamma: {value: 0.1, description: bath coupling}
  omega_c: {value: 20.0, units: rad/s, description: bath cut-off frequency}
coordinates: [q, "b[1..n]"]
kinetic: q_dot**2/2 + sum(gamma**2*(n/(i*omega_c))**2/2*b_dot[i]**2, i, 1, n)
potential: Omega**2/2*q**2 + sum(gamma**2/2*(b[i] - q)**2, i, 1, n)
checks:
  runs:
    - name: unit impulse on the oscillator
      t_end: 40
      samples: 801
      initial: {q_dot: 1}
      expect:
        q:
          value: >
            exp(-n*pi*gamma**2/(4*omega_c)*t)*sin(sqrt(Omega**2 - (n*pi*gamma**2/(4*omega_c))**2)*t)
            / sqrt(Omega**2 - (n*pi*gamma**2/(4*omega_c))**2)
          tol: 0.01    # 1% of the peak 1/omega_d; see docs/systems.md
      conserved: {energy: 1e-9}
