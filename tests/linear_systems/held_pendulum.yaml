name: held_pendulum
description: >
  A point mass m on a massless rod of length l (theta from the downward
  vertical) with a torque tau at the pivot, an input channel, and viscous
  pivot damping c. The torque tau0 = m*g*l*sin(theta0) holds it at rest at
  theta0; about that trim m l^2 dtheta'' = -m g l cos(theta0) dtheta - c dtheta',
  so with c = 0 the eigenvalues are +-i sqrt(g/l cos(theta0)). The output
  loss = rho*tau**2 (a motor's winding loss) makes D depend on the input.
parameters:
  m: {value: 1.5, units: kg, description: bob mass}
  l: {value: 0.8, units: m, description: rod length}
  g: {value: 9.81, units: m/s^2}
  c: {value: 0.0, units: N m s, description: pivot damping}
  rho: {value: 0.25, units: W/(N m)^2, description: winding loss per torque squared}
coordinates: [theta]
inputs:
  tau: {channel: true}
kinetic: m/2*l**2*theta_dot**2
potential: -m*g*l*cos(theta)
forces:
  theta: tau - c*theta_dot
outputs:
  loss: rho*tau**2
checks:
  runs:
    - name: held at 0.5 rad
      t_end: 5
      initial: {theta: 0.5}
      inputs: {tau: m*g*l*sin(0.5)}
      expect:
        theta: {value: 0.5, tol: 1e-9}
