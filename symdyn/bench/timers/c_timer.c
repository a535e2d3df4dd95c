/* Times generated functions called from C (no Python): nanoseconds per call.
 * Compiled by `symdyn bench` with -DPREFIX=<name> and the generated source; prints one
 * "function ns" line per function (best of 5 runs, the loop of timing.h).
 * Usage: ./c_timer ITERATIONS
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>

#include "timing.h"
#include ROBOT_HEADER

#define CONCAT_(a, b) a##b
#define CONCAT(a, b) CONCAT_(a, b)
#define FUNCTION(name) CONCAT(PREFIX, name)

int main(int argc, char **argv)
{
    long iterations = argc > 1 ? atol(argv[1]) : 100000;
    double q[DOF], dq[DOF], ddq[DOF], out[DOF + 3 * DOF * DOF];
    /* the state of pinocchio_tree_timer.cpp on a chain (q = its step from neutral) */
    for (int i = 0; i < DOF; ++i) {
        q[i] = 0.1 * (i % 7 + 1);
        dq[i] = 0.2 - 0.05 * (i % 9);
        ddq[i] = 0.3;
    }
    double ns;
#define TIME(label, call)                                                   \
    SYMDYN_BEST_NS(ns, iterations, 1, q[symdyn_k % DOF] += 1e-9, (call, out[0])); \
    printf("%s %.2f\n", label, ns);
    TIME("tau", FUNCTION(_tau)(q, dq, ddq, out))
    TIME("M", FUNCTION(_M)(q, out))
    TIME("C", FUNCTION(_C)(q, dq, out))
    TIME("g", FUNCTION(_g)(q, out))
    TIME("fd", FUNCTION(_fd)(q, dq, ddq, out))
    TIME("dtau", FUNCTION(_dtau)(q, dq, ddq, out))
    TIME("dfd", FUNCTION(_dfd)(q, dq, ddq, out))
    return 0;
}
