name: example_2_18
description: >
  The first-order system (2.181) of Example 2.18, written directly as
  x_dot = f(x): time-reversible under (x, y) -> (-x, -y), t -> -t, and yet with
  an attractor at (-pi/2, -pi/2) (here 3 pi/2), so not conservative. A
  first-order file is analysed only (`eomgen analyse`); it has no Lagrangian
  to derive code from.
coordinates: [x, y]
first_order:
  x: -2*cos(x) - cos(y)
  y: -2*cos(y) - cos(x)
analysis:
  involution: {x: -x, y: -y}
