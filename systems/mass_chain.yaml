name: mass_chain
description: >
  The string of masses and springs of Example 2.6 (Figure 2.2) between two
  walls: n equal masses m and n + 1 equal springs k, M q_ddot + K q = 0
  (2.54)-(2.56). The modal frequencies, the square roots of the eigenvalues of
  M^-1 K, are 2 sqrt(k/m) sin(j pi / (2 (n + 1))) for j = 1..n.
parameters:
  n: {value: 12, integer: true, description: number of masses}
  m: {value: 0.5, units: kg, description: each mass}
  k: {value: 30.0, units: N/m, description: each spring}
coordinates: ["q[1..n]"]
kinetic: sum(m/2*q_dot[i]**2, i, 1, n)
potential: k/2*q[1]**2 + sum(k/2*(q[i] - q[i-1])**2, i, 2, n) + k/2*q[n]**2
checks:
  modes:
    index: j
    frequency: 2*sqrt(k/m)*sin(j*pi/(2*(n + 1)))
    tol: 1e-9
  runs:
    - name: pluck the first mass
      t_end: 10
      initial: {"q[1]": 0.1}
      conserved: {energy: 1e-9}
