name: example_2_18
description: >
  The first-order system (2.181) of Example 2.18, written directly as
  x_dot = f(x): time-reversible under (x, y) -> (-x, -y), t -> -t, and yet with
  an attractor at (-pi/2, -pi/2) (here 3 pi/2), so not conservative. It
  derives to C and NumPy like a mechanical file (the first_order form: the
  states are x, y and nothing is solved).
coordinates: [x, y]
first_order:
  x: -2*cos(x) - cos(y)
  y: -2*cos(y) - cos(x)
analysis:
  involution: {x: -x, y: -y}
checks:
  let:
    x0: 1.0                   # the start on the diagonal
    T0: tan(x0/2 + pi/4)
  runs:
    # on the diagonal x = y the rates agree, x_dot = -3 cos(x), so
    # tan(x/2 + pi/4) = T0 exp(-3 t): the motion falls into the attractor -pi/2
    - name: diagonal into the attractor
      t_end: 6
      initial: {x: x0, y: x0}
      plot: [[x, y]]
      expect:
        x: {value: 2*atan(T0*exp(-3*t)) - pi/2, tol: 1e-9}
        y: {value: 2*atan(T0*exp(-3*t)) - pi/2, tol: 1e-9}
    # off the diagonal the motion is drawn into the same point: the linearisation there
    # has eigenvalues -1 and -3 (eomgen linearize), so after t = 20 it is within ~e^-20
    - name: off the diagonal into the attractor
      t_end: 25
      initial: {x: 1.0, y: 0.5}
      plot: [[x, y]]
      expect:
        x: {value: -pi/2, from: 20, tol: 1e-8}
        y: {value: -pi/2, from: 20, tol: 1e-8}
