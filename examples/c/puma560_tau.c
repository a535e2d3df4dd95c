/* Inverse dynamics of the Puma 560 from plain C, with no Python involved.
 *
 * Build (from the repository root):
 *   cc -O2 -std=c99 -I generated/puma560 examples/c/puma560_tau.c \
 *      generated/puma560/puma560_dynamics.c -lm -o puma560_tau
 * Run:  ./puma560_tau q1..q6 dq1..dq6 ddq1..ddq6     (18 numbers; zeros if none given)
 * Prints tau (N m), one value per line, then the forward-dynamics round trip error.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "puma560_dynamics.h"

int main(int argc, char **argv)
{
    double state[3 * PUMA560_DOF] = {0};
    if (argc != 1 && argc != 1 + 3 * PUMA560_DOF) {
        fprintf(stderr, "usage: %s [q1..q6 dq1..dq6 ddq1..ddq6]\n", argv[0]);
        return 2;
    }
    for (int i = 1; i < argc; ++i) state[i - 1] = strtod(argv[i], NULL);
    const double *q = state, *dq = state + PUMA560_DOF, *ddq = state + 2 * PUMA560_DOF;

    double tau[PUMA560_DOF];
    puma560_tau(q, dq, ddq, tau);
    for (int i = 0; i < PUMA560_DOF; ++i) printf("%.17g\n", tau[i]);

    double back[PUMA560_DOF];
    if (puma560_fd(q, dq, tau, back) != 0) {
        fprintf(stderr, "mass matrix not positive definite\n");
        return 1;
    }
    double error = 0.0;
    for (int i = 0; i < PUMA560_DOF; ++i) error = fmax(error, fabs(back[i] - ddq[i]));
    printf("fd round trip error %.3e\n", error);
    return 0;
}
