/*
** The engine's own ln and pow: every transcendental function on the
** state's path (beta(e) in models/material.c, EEPA's powers in
** models/eepa.h and engine/world.c) goes through these instead of libm.
**
** A libm may round its last bit differently from another libm, from its
** own next version, or from itself on another CPU (glibc picks FMA or
** non-FMA code at run time), and each such bit parts a run from its golden.
** These functions use only +, -, *, / on doubles, integer operations on
** their bits, and tables of constants (portable_math_tables.h, computed by
** scripts/portable_math.py): IEEE-754 rounds each of those operations
** exactly, so the result is the same bits on every conforming platform,
** compiler and CPU, given double evaluation (FLT_EVAL_METHOD 0) and no
** contraction into FMA (-ffp-contract=off, which the build passes).
**
** Accuracy against 256-bit references (tests/unit/test_portable_math.c;
** docs/determinism.md, "Math functions of the state"): ln within 0.505 ulp
** (0.5000 measured), x^y within 0.505 ulp over the engine's ranges and
** 0.52 ulp elsewhere. Neither is proven correctly rounded.
*/
#ifndef DT_COMMON_PORTABLE_MATH_H
#define DT_COMMON_PORTABLE_MATH_H

/* ln x. x = 0: -inf; x < 0 or NaN: NaN; +inf: +inf. */
double dt_log(double x);

/* x^y for x >= 0 (the engine never raises a negative number): y = 0 or
** x = 1 give 1 (even with a NaN); x < 0, or a NaN otherwise: NaN; x = 0
** (either sign): +0 for y > 0, +inf for y < 0; overflow +inf, underflow
** +0. Results below 2^-1022 (none in the engine) are within 1 ulp. */
double dt_pow(double x, double y);

#endif
