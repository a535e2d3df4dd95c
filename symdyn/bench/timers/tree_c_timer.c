/* Times a tree's generated functions called from C (no Python): nanoseconds per call of
 * the single-state entry points and per state of the blocked ones.
 *
 * Compiled by `symdyn bench` (symdyn/bench/tree.py, symdyn/bench/timer_build.py) with the
 * generated units and
 *   -DROBOT_HEADER="<name>_dynamics.h"   the generated header
 *   -DTIMED_CALLS="calls.h"              written from the manifest: the state (Q0, V0,
 *                                        A0, TAU0), NQ, NV, FIRST (the first joint entry
 *                                        of q), OUT_SIZE, and one TIME(label, call) or
 *                                        TIME_BLOCKED(label, call) line per function
 *   -DBATCH=<states of a blocked call>
 * Prints one "label ns" line per call (best of 5 runs, the loop of timing.h).  The loop
 * nudges one joint entry of q per call (never the quaternion) so that nothing is hoisted
 * out of it.
 * Usage: ./tree_c_timer ITERATIONS
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "timing.h"
#include ROBOT_HEADER

#define TIMED_STATE
#include TIMED_CALLS
#undef TIMED_STATE

int main(int argc, char **argv)
{
    long iterations = argc > 1 ? atol(argv[1]) : 100000;
    long blocked_iterations = iterations / BATCH > 0 ? iterations / BATCH : 1;
    static double q[NQ], v[NV], a[NV], tau[NV], out[OUT_SIZE];
    double *Q = malloc(sizeof(double) * BATCH * NQ), *V = malloc(sizeof(double) * BATCH * NV);
    double *A = malloc(sizeof(double) * BATCH * NV), *TAU = malloc(sizeof(double) * BATCH * NV);
    double *OUT = malloc(sizeof(double) * BATCH * OUT_SIZE);
    if (!Q || !V || !A || !TAU || !OUT) {
        fprintf(stderr, "out of memory\n");
        return 2;
    }
    memcpy(q, Q0, sizeof q);
    memcpy(v, V0, sizeof v);
    memcpy(a, A0, sizeof a);
    memcpy(tau, TAU0, sizeof tau);
    for (long s = 0; s < BATCH; ++s) {
        memcpy(Q + s * NQ, Q0, sizeof q);
        memcpy(V + s * NV, V0, sizeof v);
        memcpy(A + s * NV, A0, sizeof a);
        memcpy(TAU + s * NV, TAU0, sizeof tau);
        if (NQ > FIRST) Q[s * NQ + FIRST + s % (NQ - FIRST)] += 1e-3 * (double)s / BATCH;
    }
    double ns;
#define NUDGE(array) do { if (NQ > FIRST) array[FIRST + symdyn_k % (NQ - FIRST)] += 1e-9; } while (0)
#define TIME(label, call)                                                   \
    SYMDYN_BEST_NS(ns, iterations, 1, NUDGE(q), (call, out[0]));            \
    printf("%s %.2f\n", label, ns);
#define TIME_BLOCKED(label, call)                                           \
    SYMDYN_BEST_NS(ns, blocked_iterations, BATCH, NUDGE(Q), (call, OUT[0])); \
    printf("%s %.2f\n", label, ns);
#include TIMED_CALLS
    free(Q); free(V); free(A); free(TAU); free(OUT);
    return 0;
}
