name: two_mass_relative
description: >
  Two masses on springs (Example 2.6 with n = 2), written in relative
  coordinates: x1 is the first mass's displacement and d = x2 - x1 the
  second's relative to it. The mass matrix [[m1 + m2, m2], [m2, m2]] is dense
  but constant, so the emitted C factors it once per parameter set. The modal
  frequencies are the roots of m1 m2 w**4 - (k1 m2 + k2 (m1 + m2)) w**2 + k1 k2 = 0.
parameters:
  m1: {value: 2.0, units: kg}
  m2: {value: 0.5, units: kg}
  k1: {value: 30.0, units: N/m, description: spring from the wall to mass 1}
  k2: {value: 12.0, units: N/m, description: spring between the masses}
coordinates: [x1, d]
kinetic: m1/2*x1_dot**2 + m2/2*(x1_dot + d_dot)**2
potential: k1/2*x1**2 + k2/2*d**2
outputs:
  x2: x1 + d
checks:
  modes:
    index: j      # j = 1 (slow mode, minus sign) and 2 (fast mode, plus sign)
    frequency: >
      sqrt(((k1*m2 + k2*(m1 + m2)) + (-1)**j*sqrt((k1*m2 + k2*(m1 + m2))**2 - 4*m1*m2*k1*k2))
           / (2*m1*m2))
    tol: 1e-9
  runs:
    - name: free vibration
      t_end: 20
      initial: {x1: 0.1, d: -0.05}
      conserved: {energy: 1e-9}
