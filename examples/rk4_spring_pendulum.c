/* Integrate an eomgen header in plain C: the spring pendulum of Example 2.7 with
 * classical fourth-order Runge-Kutta. Build and run with `make -C examples run`.
 * Prints the final state and the energy drift, which RK4 at dt = 1e-3 keeps
 * below 1e-8 J over 10 s; exits 1 if it does not. */
#include <stdio.h>
#include <math.h>

#include "../generated/spring_pendulum/spring_pendulum.h"

#define NX SPRING_PENDULUM_NX

static int step(double t, double h, double *x, const double *p)
{
    double k1[NX], k2[NX], k3[NX], k4[NX], tmp[NX];
    int i, status = 0;
    status |= spring_pendulum_rhs(t, x, p, NULL, k1);
    for (i = 0; i < NX; ++i) tmp[i] = x[i] + 0.5 * h * k1[i];
    status |= spring_pendulum_rhs(t + 0.5 * h, tmp, p, NULL, k2);
    for (i = 0; i < NX; ++i) tmp[i] = x[i] + 0.5 * h * k2[i];
    status |= spring_pendulum_rhs(t + 0.5 * h, tmp, p, NULL, k3);
    for (i = 0; i < NX; ++i) tmp[i] = x[i] + h * k3[i];
    status |= spring_pendulum_rhs(t + h, tmp, p, NULL, k4);
    for (i = 0; i < NX; ++i) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    return status;
}

int main(void)
{
    double p[SPRING_PENDULUM_NP] = SPRING_PENDULUM_DEFAULT_PARAMETERS;
    double x[NX] = {0.0};
    double y0[SPRING_PENDULUM_NY], y[SPRING_PENDULUM_NY];
    const double h = 1e-3;
    double drift;
    int k;

    p[SPRING_PENDULUM_P_K] = 25.0; /* parameters are addressable by name */
    x[SPRING_PENDULUM_X_R] = 0.1;
    x[SPRING_PENDULUM_X_THETA] = 0.8;
    x[SPRING_PENDULUM_X_THETA_DOT] = 0.3;
    spring_pendulum_outputs(0.0, x, p, NULL, y0);
    for (k = 0; k < 10000; ++k) {
        if (step(k * h, h, x, p) != 0) {
            fprintf(stderr, "singular mass matrix at t = %g\n", k * h);
            return 2;
        }
    }
    spring_pendulum_outputs(10.0, x, p, NULL, y);
    drift = fabs(y[SPRING_PENDULUM_Y_ENERGY] - y0[SPRING_PENDULUM_Y_ENERGY]);
    printf("t = 10: r = %.9f, theta = %.9f, energy drift = %.2e J\n",
           x[SPRING_PENDULUM_X_R], x[SPRING_PENDULUM_X_THETA], drift);
    return drift < 1e-8 ? 0 : 1;
}
