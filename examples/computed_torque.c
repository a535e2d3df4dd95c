/* Computed-torque control of the Puma 560 in plain C against the generated header.
 *
 *   tau = M(q) (ddq_d + KD e' + KP e) + h(q, dq),   e = q_d - q
 *
 * The closed loop is integrated with RK4 at dt = 1 ms for 4 s from an initial error of
 * 0.05 rad; prints the largest tracking error after a 1.5 s transient; exit status 0 when
 * it is below 1e-6 rad.
 * Build: cc -O2 -std=c99 -I generated/puma560 examples/computed_torque.c \
 *           generated/puma560/puma560_dynamics.c -lm -o computed_torque
 */
#include <math.h>
#include <stdio.h>

#include "puma560_dynamics.h"

#define N PUMA560_DOF
static const double PI = 3.14159265358979323846;
static const double KP = 400.0, KD = 40.0;
static const double AMPLITUDE[N] = {0.6, -0.5, 0.4, 0.8, -0.7, 1.0};
static const double FREQUENCY[N] = {0.5, 0.4, 0.6, 0.7, 0.5, 0.8};
static const double OFFSET[N] = {0.0, -0.3, 0.5, 0.0, 0.4, 0.0};

static void reference(double t, double *q, double *dq, double *ddq)
{
    for (int i = 0; i < N; ++i) {
        const double w = 2.0 * PI * FREQUENCY[i];
        q[i] = OFFSET[i] + AMPLITUDE[i] * sin(w * t);
        dq[i] = AMPLITUDE[i] * w * cos(w * t);
        ddq[i] = -AMPLITUDE[i] * w * w * sin(w * t);
    }
}

static void closed_loop(double t, const double *q, const double *dq, double *ddq)
{
    double q_d[N], dq_d[N], ddq_d[N], command[N], mass[N * N], bias[N], tau[N];
    reference(t, q_d, dq_d, ddq_d);
    for (int i = 0; i < N; ++i)
        command[i] = ddq_d[i] + KD * (dq_d[i] - dq[i]) + KP * (q_d[i] - q[i]);
    puma560_M(q, mass);
    puma560_h(q, dq, bias);
    for (int i = 0; i < N; ++i) {
        tau[i] = bias[i];
        for (int j = 0; j < N; ++j) tau[i] += mass[i * N + j] * command[j];
    }
    puma560_fd(q, dq, tau, ddq);
}

int main(void)
{
    const double dt = 1e-3, t_end = 4.0, transient = 1.5;
    double q[N], dq[N], unused[N];
    reference(0.0, q, dq, unused);
    for (int i = 0; i < N; ++i) q[i] += 0.05;
    double worst = 0.0;
    const long steps = lround(t_end / dt);
    for (long k = 0; k < steps; ++k) {
        const double t = k * dt;
        double k1[N], k2[N], k3[N], k4[N], qs[N], vs[N];
        closed_loop(t, q, dq, k1);
        for (int i = 0; i < N; ++i) { qs[i] = q[i] + 0.5 * dt * dq[i]; vs[i] = dq[i] + 0.5 * dt * k1[i]; }
        closed_loop(t + 0.5 * dt, qs, vs, k2);
        double v2[N];
        for (int i = 0; i < N; ++i) v2[i] = vs[i];
        for (int i = 0; i < N; ++i) { qs[i] = q[i] + 0.5 * dt * v2[i]; vs[i] = dq[i] + 0.5 * dt * k2[i]; }
        closed_loop(t + 0.5 * dt, qs, vs, k3);
        double v3[N];
        for (int i = 0; i < N; ++i) v3[i] = vs[i];
        for (int i = 0; i < N; ++i) { qs[i] = q[i] + dt * v3[i]; vs[i] = dq[i] + dt * k3[i]; }
        closed_loop(t + dt, qs, vs, k4);
        for (int i = 0; i < N; ++i) {
            q[i] += dt / 6.0 * (dq[i] + 2.0 * v2[i] + 2.0 * v3[i] + vs[i]);
            dq[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if ((k + 1) * dt >= transient) {
            double q_d[N], dq_d[N], ddq_d[N];
            reference((k + 1) * dt, q_d, dq_d, ddq_d);
            for (int i = 0; i < N; ++i) worst = fmax(worst, fabs(q[i] - q_d[i]));
        }
    }
    printf("max error after %.1f s: %.3e rad\n", transient, worst);
    return worst < 1e-6 ? 0 : 1;
}
