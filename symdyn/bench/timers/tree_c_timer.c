/* Times a tree's generated functions called from C (no Python): nanoseconds per call of
 * the single-state entry points and per state of the blocked ones.
 *
 * Compiled by `symdyn bench` (symdyn/bench/tree.py) with the generated source and
 *   -DROBOT_HEADER="<name>_dynamics.h"   the generated header
 *   -DTIMED_CALLS="calls.h"              written from the manifest: the state (Q0, V0,
 *                                        A0, TAU0), NQ, NV, FIRST (the first joint entry
 *                                        of q), OUT_SIZE, and one TIME(label, call) or
 *                                        TIME_BLOCKED(label, call) line per function
 *   -DBATCH=<states of a blocked call>
 * Prints one "label ns" line per call (best of 5 runs).  The loop nudges one joint entry
 * of q per call (never the quaternion) so that nothing is hoisted out of it.
 * Usage: ./tree_c_timer ITERATIONS
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include ROBOT_HEADER

#define TIMED_STATE
#include TIMED_CALLS
#undef TIMED_STATE

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static volatile double sink;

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
    double start, seconds, best;
#define NUDGE(array, k) do { if (NQ > FIRST) array[FIRST + (k) % (NQ - FIRST)] += 1e-9; } while (0)
/* best of 5 runs of `count` calls, each nudging `state` first; ns per call / `per` */
#define TIMED_LOOP(label, count, per, state, result, call)                  \
    best = 1e300;                                                           \
    for (int repeat = 0; repeat < 5; ++repeat) {                            \
        start = now();                                                      \
        for (long k = 0; k < (count); ++k) {                                \
            NUDGE(state, k);                                                \
            call;                                                           \
            sink = result[0];                                               \
        }                                                                   \
        seconds = now() - start;                                            \
        if (seconds < best) best = seconds;                                 \
    }                                                                       \
    printf("%s %.2f\n", label, 1e9 * best / ((double)(count) * (per)));
#define TIME(label, call) TIMED_LOOP(label, iterations, 1, q, out, call)
#define TIME_BLOCKED(label, call) TIMED_LOOP(label, blocked_iterations, BATCH, Q, OUT, call)
#include TIMED_CALLS
    free(Q); free(V); free(A); free(TAU); free(OUT);
    return 0;
}
