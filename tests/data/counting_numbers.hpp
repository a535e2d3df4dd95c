// Counting numbers for the generated C compiled as C++ (tests/test_operation_counts.py): every
// arithmetic operation on a value that is not a constant is tallied, by the rules of
// symdyn/codegen/counting.py, so that the C module's arithmetic is counted independently of
// the numba module's.  Constants are literals and values computed from literals only (a
// compiler folds them); a value assigned into an array is not a constant; negation and
// comparisons are free, and comparisons take the common path (x > 0 true, x < 0 false).
#include <cmath>
#include <cstdio>
#include <math.h>

struct Tally { long multiplications = 0, additions = 0, divisions = 0, functions = 0; };
static Tally tally;

struct Counted {
    bool constant;
    double value;
    Counted() : constant(false), value(0.0) {}
    Counted(double v) : constant(true), value(v) {}
    Counted(const Counted &other) = default;
    Counted &operator=(const Counted &other) { constant = false; value = other.value; return *this; }
    explicit operator int() const { return (int)value; }
    explicit operator long() const { return (long)value; }
    explicit operator double() const { return value; }
};

static Counted counted(long &kind, bool constant) {
    if (constant) return Counted(0.0);
    ++kind;
    return Counted();
}
static Counted operator+(const Counted &a, const Counted &b) { return counted(tally.additions, a.constant && b.constant); }
static Counted operator-(const Counted &a, const Counted &b) { return counted(tally.additions, a.constant && b.constant); }
static Counted operator*(const Counted &a, const Counted &b) { return counted(tally.multiplications, a.constant && b.constant); }
static Counted operator/(const Counted &a, const Counted &b) { return counted(tally.divisions, a.constant && b.constant); }
static Counted operator-(const Counted &a) { return a; }
static Counted &operator+=(Counted &a, const Counted &b) { a = a + b; return a; }
static Counted &operator-=(Counted &a, const Counted &b) { a = a - b; return a; }
static Counted &operator*=(Counted &a, const Counted &b) { a = a * b; return a; }
static bool operator>(const Counted &, const Counted &) { return true; }
static bool operator>=(const Counted &, const Counted &) { return true; }
static bool operator<(const Counted &, const Counted &) { return false; }
static bool operator<=(const Counted &, const Counted &) { return false; }
static bool operator==(const Counted &a, const Counted &b) { return a.value == b.value; }

// <math.h> functions (and the generated symdyn_sign, which the test points here).
static Counted function(const Counted &a) { return counted(tally.functions, a.constant); }
static Counted function(const Counted &a, const Counted &b) { return counted(tally.functions, a.constant && b.constant); }
#define SYMDYN_COUNTED_FUNCTION(name) static Counted name(const Counted &a) { return function(a); }
SYMDYN_COUNTED_FUNCTION(sin) SYMDYN_COUNTED_FUNCTION(cos) SYMDYN_COUNTED_FUNCTION(tan)
SYMDYN_COUNTED_FUNCTION(exp) SYMDYN_COUNTED_FUNCTION(log) SYMDYN_COUNTED_FUNCTION(sqrt)
SYMDYN_COUNTED_FUNCTION(fabs)
static Counted atan2(const Counted &a, const Counted &b) { return function(a, b); }
static bool isfinite(const Counted &) { return true; }

// The generated code's doubles become counting numbers.
#undef NAN
#define NAN Counted(0.0)
#define restrict
#define double Counted
