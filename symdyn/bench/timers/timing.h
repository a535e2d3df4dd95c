/* The one timing loop of symdyn's timers (C and C++): c_timer.c, tree_c_timer.c and
 * pinocchio_tree_timer.cpp include it, so that both sides of a benchmark are timed by the
 * same loop.
 *
 *   SYMDYN_BEST_NS(best, count, per, nudge, result...)
 *
 * sets `best` to the nanoseconds per call (divided by `per`, the states of one call) of the
 * best of SYMDYN_REPEATS runs of `count` iterations of
 *
 *   nudge;  symdyn_sink = (result);
 *
 * `nudge` is a statement that may use the iteration counter `symdyn_k` (it changes one
 * joint entry of the state a little, so that nothing is hoisted out of the loop); `result`
 * calls the timed function and gives one double of its output (stored in a volatile, so
 * that the call is never optimised away; it may contain commas).  Monotonic clock.
 * A C file defines _POSIX_C_SOURCE (199309L or later) before its first #include.
 */
#ifndef SYMDYN_TIMING_H
#define SYMDYN_TIMING_H

#include <time.h>

#define SYMDYN_REPEATS 5

static double symdyn_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static volatile double symdyn_sink;

#define SYMDYN_BEST_NS(best, count, per, nudge, ...)                              \
    do {                                                                          \
        double symdyn_best = 1e300;                                               \
        for (int symdyn_repeat = 0; symdyn_repeat < SYMDYN_REPEATS; ++symdyn_repeat) { \
            double symdyn_start = symdyn_now();                                   \
            for (long symdyn_k = 0; symdyn_k < (long)(count); ++symdyn_k) {       \
                nudge;                                                            \
                symdyn_sink = (__VA_ARGS__);                                      \
            }                                                                     \
            double symdyn_seconds = symdyn_now() - symdyn_start;                  \
            if (symdyn_seconds < symdyn_best) symdyn_best = symdyn_seconds;       \
        }                                                                         \
        (best) = 1e9 * symdyn_best / ((double)(count) * (double)(per));           \
    } while (0)

#endif
