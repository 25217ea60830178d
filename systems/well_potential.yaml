name: well_potential
description: >
  Unit mass in the well-like potential V = (x**4 - x**6)/2 of Example 2.17.
  From x(0) = 1 at rest, x(t) = (1 - t**2)**(-1/2): the mass reaches infinity
  at t = 1 while T + V stays 0. The check stops at t = 0.9 (x = 2.29).
coordinates: [x]
kinetic: x_dot**2/2
potential: (x**4 - x**6)/2
checks:
  runs:
    - name: escape to infinity
      t_end: 0.9
      samples: 91
      initial: {x: 1, x_dot: 0}
      expect:
        x: (1 - t**2)**(-1/2)
        x_dot: t*(1 - t**2)**(-3/2)
        energy: 0
