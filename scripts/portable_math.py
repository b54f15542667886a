"""The constants of src/common/portable_math.c and the reference values its
unit test checks it against (tests/unit/test_portable_math.c), computed with
mpmath at 256 bits. Needs mpmath (Debian: apt-get install python3-mpmath).

    /usr/bin/python3 scripts/portable_math.py tables > src/common/portable_math_tables.h
    /usr/bin/python3 scripts/portable_math.py reference > tests/unit/data/portable_math.txt
    /usr/bin/python3 scripts/portable_math.py measure 100   # the C code on 100x as many cases

`tables` also computes, into the header's comments, the two bounds the
implementation's error analysis rests on: the largest reduced argument of
each polynomial (from the table's own numbers, not from the design) and the
polynomial's largest error over it (at 4001 points, with the coefficients
rounded to double, i.e. the polynomial the C code has; the error is a power
series led by the first omitted term, largest at the ends).

Every double is rounded from an exact rational (fractions.Fraction of the
mpmath value; Python's int / int division is correctly rounded), so the
output is the same wherever the script runs."""
import random
import sys
from fractions import Fraction

from mpmath import mp, mpf

mp.prec = 256

LOG_N = 128     # log: the reduced m is nearest to c_j = 1 + j / 128
LOG_J_MIN, LOG_J_MAX = -37, 53   # the j of m in [sqrt(1/2), sqrt(2)]
LOG_R_BITS = 26  # r_j ~ 1 / c_j with 26 significant bits: m_hi r_j, m_lo r_j exact
LOG_DEGREE = 8   # log1p(u) - u = sum_{k=2..8} (-1)^(k+1) u^k / k (Taylor)
EXP_N = 128     # exp: 2^(j / 128) from a table
EXP_DEGREE = 6   # expm1(r) = sum_{k=1..6} r^k / k! (Taylor)
LN2_HI_BITS = 42   # e ln2_hi exact for |e| < 2^11
EXP_C_HI_BITS = 35  # n (ln2 / 128)_hi exact for |n| < 2^18


def exact(x):
    """x (Fraction, float, int or mpf) as an exact Fraction."""
    if isinstance(x, type(mpf(0))):
        sign, man, exp, _ = x._mpf_
        if not man and exp:
            raise ValueError(f"not a finite number: {x}")
        return (-1) ** sign * Fraction(int(man)) * Fraction(2) ** int(exp)
    return Fraction(x)


def nearest(x):
    """The double nearest to the exact value x."""
    return float(exact(x))


def split(x):
    """(hi, lo): hi the double nearest x, lo the double nearest x - hi."""
    f = exact(x)
    hi = float(f)
    return hi, float(f - Fraction(hi))


def round_bits(x, bits):
    """x rounded to `bits` significant bits, to nearest (ties away; never a tie here)."""
    f = exact(x)
    e = 0
    while abs(f) >= 2:
        f /= 2
        e += 1
    while abs(f) < 1:
        f *= 2
        e -= 1
    scaled = f * 2 ** (bits - 1)
    n = int(scaled + Fraction(1, 2)) if scaled >= 0 else -int(-scaled + Fraction(1, 2))
    return float(Fraction(n) * Fraction(2) ** (e - bits + 1))


def mpf_of(x):
    f = exact(x)
    return mpf(f.numerator) / mpf(f.denominator)


def hexf(x):
    return float.hex(x)


def log_table():
    rows = []
    for j in range(LOG_J_MIN, LOG_J_MAX + 1):
        c = Fraction(LOG_N + j, LOG_N)
        r = 1.0 if j == 0 else round_bits(1 / c, LOG_R_BITS)
        t_hi, t_lo = split(-mp.log(mpf_of(r)))
        rows.append((j, r, t_hi, t_lo))
    return rows


def log_reduced_bound(rows):
    """max |m r_j - 1| over the m that take each j: m in [sqrt(1/2), sqrt(2)]
    rounds to j = round((m - 1) 128), ties up (the C code adds 0.5 and truncates)."""
    worst = Fraction(0)
    lo_m, hi_m = mpf(1) / mp.sqrt(2), mp.sqrt(2)
    for j, r, _, _ in rows:
        a = max(Fraction(LOG_N + j, LOG_N) - Fraction(1, 2 * LOG_N), Fraction(nearest(lo_m)))
        b = min(Fraction(LOG_N + j, LOG_N) + Fraction(1, 2 * LOG_N), Fraction(nearest(hi_m)))
        for m in (a, b):
            worst = max(worst, abs(m * Fraction(r) - 1))
    return worst


def log_coefficients():
    return [-0.5] + [nearest(Fraction((-1) ** (k + 1), k)) for k in range(3, LOG_DEGREE + 1)]


def poly_error(coeffs, first, exact, bound, points=4001):
    """max over |u| <= bound of |sum_k c_k u^(first + k) - exact(u)|, on a grid
    that includes both ends; the error is a smooth odd-ish power series, largest
    at an end, so the grid is a check, not the argument."""
    worst = mpf(0)
    b = mpf_of(bound)
    for i in range(points):
        u = -b + 2 * b * i / (points - 1)
        p = mpf(0)
        for k in reversed(range(len(coeffs))):
            p = p * u + mpf_of(coeffs[k])
        p *= u ** first
        worst = max(worst, abs(p - exact(u)))
    return worst


def exp_table():
    return [split(mpf(2) ** (mpf(j) / EXP_N)) for j in range(EXP_N)]


def exp_coefficients():
    from math import factorial
    return [nearest(Fraction(1, factorial(k))) for k in range(2, EXP_DEGREE + 1)]


def log2_bits(x):
    return float(mp.log(mpf_of(x), 2)) if x else float("-inf")


def tables():
    out = sys.stdout.write
    rows = log_table()
    u_max = log_reduced_bound(rows)
    log_c = log_coefficients()
    log_err = poly_error(log_c, 2, lambda u: mp.log1p(u) - u, u_max)
    ln2 = mp.log(2)
    ln2_hi = round_bits(ln2, LN2_HI_BITS)
    ln2_lo = nearest(ln2 - mpf_of(ln2_hi))
    c = ln2 / EXP_N
    c_hi = round_bits(c, EXP_C_HI_BITS)
    c_lo = nearest(c - mpf_of(c_hi))
    inv_c = nearest(EXP_N / ln2)
    # For |z| <= 746, so |n| < 2^17.1: n is within 1/2 + 2^-34.9 of z / C
    # (t = z EXP_INV_STEP rounded), |n| |C - C_hi| <= 2^-17.9 C, and
    # r_lo = zl - n C_lo adds at most 2^-42.5 + 2^-17.9 C: |r| < C/2 (1 + 2^-14).
    r_max = exact(c / 2 * (1 + mpf(2) ** -14))
    exp_c = exp_coefficients()
    exp_err = poly_error([1.0] + exp_c, 1, mp.expm1, r_max)
    out(f"""/*
** The constants of portable_math.c, written by scripts/portable_math.py
** (mpmath at 256 bits; every double rounded to nearest from the exact value).
** Included once, by portable_math.c. Do not edit: re-run the script.
**
** log: x = 2^e m, m in [sqrt(1/2), sqrt(2)], j = round((m - 1) 128) in
** [{LOG_J_MIN}, {LOG_J_MAX}]; r_j ~ 1 / (1 + j/128) with {LOG_R_BITS} significant bits (r_0 = 1),
** -ln r_j as hi + lo. Largest reduced argument |u| = |m r_j - 1|:
**   {float(u_max):.6g} (2^{log2_bits(u_max):.3f})
** log1p(u) - u by its Taylor polynomial of degree {LOG_DEGREE}, coefficients rounded to
** double; largest error over |u| <= that bound: 2^{log2_bits(log_err):.2f}
**
** exp: z = n ln2/128 + r, 2^(j/128) for j = n mod 128 as hi + lo; |r| <= {float(r_max):.6g}
** (2^{log2_bits(r_max):.3f}). expm1(r) by its Taylor polynomial of degree {EXP_DEGREE}; largest
** error over that range, relative to exp(r): 2^{log2_bits(exp_err):.2f}
*/
""")
    out(f"#define LN2_HI {hexf(ln2_hi)}  /* ln 2 to {LN2_HI_BITS} bits */\n")
    out(f"#define LN2_LO {hexf(ln2_lo)}\n")
    out(f"#define EXP_INV_STEP {hexf(inv_c)}  /* 128 / ln 2 */\n")
    out(f"#define EXP_STEP_HI {hexf(c_hi)}  /* ln 2 / 128 to {EXP_C_HI_BITS} bits */\n")
    out(f"#define EXP_STEP_LO {hexf(c_lo)}\n\n")
    out(f"#define LOG_J_MIN ({LOG_J_MIN})\n\n")
    out("/* log1p(u) - u = u^2 (c[0] + u (c[1] + ...)): (-1)^(k+1) / k for k = 2 .. %d */\n" % LOG_DEGREE)
    out("static const double log1p_coeff[%d] = {\n" % len(log_c))
    out("".join(f"    {hexf(v)},\n" for v in log_c))
    out("};\n\n")
    out("/* expm1(r) = r + r^2 (c[0] + r (c[1] + ...)): 1 / k! for k = 2 .. %d */\n" % EXP_DEGREE)
    out("static const double expm1_coeff[%d] = {\n" % len(exp_c))
    out("".join(f"    {hexf(v)},\n" for v in exp_c))
    out("};\n\n")
    out("/* j = %d .. %d: r_j, then -ln r_j = hi + lo */\n" % (LOG_J_MIN, LOG_J_MAX))
    out("static const struct log_entry { double r, neg_log_r_hi, neg_log_r_lo; } log_table[%d] = {\n" % len(rows))
    out("".join(f"    {{{hexf(r)}, {hexf(h)}, {hexf(lo)}}},  /* {j} */\n" for j, r, h, lo in rows))
    out("};\n\n")
    out("/* j = 0 .. 127: 2^(j/128) = hi + lo */\n")
    out("static const struct exp_entry { double hi, lo; } exp_table[%d] = {\n" % EXP_N)
    out("".join(f"    {{{hexf(h)}, {hexf(lo)}}},\n" for h, lo in exp_table()))
    out("};\n")


def log_uniform(rng, lo, hi):
    """A double spread evenly in log between lo and hi (the script's own
    random numbers: only the committed output matters)."""
    return float(mpf(lo) * (mpf(hi) / mpf(lo)) ** mpf(rng.random()))


def cases(scale=1):
    """(range, kind, x, y) of every case: the engine's ranges, then the rest
    of the domain and its edges. `scale` multiplies the random ones."""
    rng = random.Random(20)
    # ln e for restitution e in [0.01, 1): beta(e)
    for _ in range(800 * scale):
        yield "restitution", "log", log_uniform(rng, 0.01, 1.0), 0.0
    for k in range(1, 100):
        yield "restitution", "log", k / 100, 0.0
    # around 1, where ln x ~ x - 1 must stay accurate relative to itself
    for k in range(1, 40):
        yield "near 1", "log", 1.0 + k * 2.0 ** -52, 0.0
        yield "near 1", "log", 1.0 - k * 2.0 ** -53, 0.0
    for _ in range(40 * scale):
        yield "near 1", "log", 1.0 + rng.random() * 2.0 ** -rng.randint(8, 50), 0.0
        yield "near 1", "log", 1.0 - rng.random() * 2.0 ** -rng.randint(8, 50), 0.0
    # the table's seams (m = 1 + (j + 1/2)/128), sqrt 2, powers of 2, extremes
    for j in range(LOG_J_MIN, LOG_J_MAX + 1):
        seam = 1.0 + (j + 0.5) / LOG_N
        for d in (-1, 0, 1):
            yield "edges", "log", seam + d * 2.0 ** -52, 0.0
    for m in map(float.fromhex, ("0x1.6a09e667f3bccp0", "0x1.6a09e667f3bcdp0", "0x1.6a09e667f3bcep0")):
        for e in (-1, 0, 1, 700):
            yield "edges", "log", m * 2.0 ** e, 0.0
    for e in (-1074, -1060, -1023, -1022, -1021, -100, -1, 1, 2, 100, 1023):
        yield "edges", "log", 2.0 ** e, 0.0
    for x in (5e-324, 2.2250738585072009e-308, 1.7976931348623157e308, 1 - 2.0 ** -53, 2.718281828459045):
        yield "edges", "log", x, 0.0
    for _ in range(300 * scale):
        yield "anywhere", "log", 2.0 ** rng.uniform(-1070, 1020), 0.0

    exponents = [1.5, 1.6, 1.7, 1.75, 1.8, 1.9, 2.0] + [rng.uniform(1.5, 2.0) for _ in range(13)]
    # the engine's delta^m and delta^chi: overlaps 1e-12 .. 1e-2
    for m in exponents:
        for _ in range(120 * scale):
            yield "overlap^m", "pow", log_uniform(rng, 1e-12, 1e-2), m
    # delta_min = (d_e^m - pull / k2)^(1/m) and lambda_p^(1/m): 1/m as the engine rounds it
    for m in exponents:
        inv = 1.0 / m
        for _ in range(60 * scale):
            yield "x^(1/m)", "pow", log_uniform(rng, 1e-24, 1e-4), inv
        for _ in range(15 * scale):
            yield "x^(1/m)", "pow", rng.random(), inv
    for lam in (0.05, 0.1, 0.2, 0.3, 0.5, 0.9, 0.99):
        for m in exponents[:7]:
            yield "x^(1/m)", "pow", lam, 1.0 / m
    # anywhere with a normal result: |y| <= 4, x^y in [2^-1000, 2^1000]
    for _ in range(400 * scale):
        y = rng.uniform(-4, 4)
        yield "anywhere", "pow", 2.0 ** max(-1020, min(1020, rng.uniform(-1000, 1000) / y)), y
    # x near 1 with a y large enough that y ln x is anywhere in [-700, 700]:
    # where ln x must be accurate relative to itself
    for _ in range(200 * scale):
        x = 1.0
        while x == 1.0:
            x = 1.0 + rng.uniform(-1, 1) * 2.0 ** -rng.randint(5, 45)
        yield "near 1, large y", "pow", x, float(rng.uniform(-700, 700) / mp.log(mpf_of(x)))
    # exact results, results at the ends of the range
    for x, y in ((4.0, 0.5), (0.25, 1.5), (2.0, 10.0), (9.0, 1.5), (1e-6, 2.0), (0.5, 2.0), (3.0, 2.0),
                 (1.0, 1.7), (1.0, -3.0), (7.0, 1.0), (7.0, -1.0), (2.0, -1074.0), (2.0, 1023.0),
                 (2.0, 1023.5), (0.5, 1074.0), (10.0, 308.0), (10.0, -307.0), (1 + 2.0 ** -52, 2.0 ** 52),
                 (1 - 2.0 ** -53, 2.0 ** 53), (1.0 + 2.0 ** -30, 1e9), (2.0, 0.5), (1e-300, 1.02),
                 (1e300, 1.02), (1e-12, 0.5), (1e-12, 0.6666666666666666)):
        yield "edges", "pow", x, y


def exact_value(kind, x, y):
    return mp.log(mpf_of(x)) if kind == "log" else mpf_of(x) ** mpf_of(y)


def reference():
    lines = []
    for _, kind, x, y in cases():
        hi, lo = split(exact_value(kind, x, y))
        lines.append(f"{kind} {hexf(x)} {hexf(y)} {hexf(hi)} {hexf(lo)}\n")
    sys.stdout.write(f"""# Reference values of ln x and x^y for tests/unit/test_portable_math.c,
# written by scripts/portable_math.py reference (mpmath at 256 bits).
# One case a line: kind x y hi lo (hex doubles); the exact value is hi + lo
# to about 2^-106 relative; y is 0 for log. {len(lines)} cases.
""")
    sys.stdout.write("".join(lines))


def ulps(got, value):
    """|got - value| in ulps of value (the binade of the exact value)."""
    v = exact(value)
    if v == 0:
        return 0.0 if got == 0 else float("inf")
    e = 0
    a = abs(v)
    while a >= 2:
        a /= 2
        e += 1
    while a < 1:
        a *= 2
        e -= 1
    ulp = Fraction(2) ** max(e - 52, -1074)
    return float(abs(Fraction(got) - v) / ulp)


def measure(scale):
    """The C functions' error on `scale` times the reference's random cases:
    compiles src/common/portable_math.c into a temporary shared library
    (cc, -O2 -ffp-contract=off) and calls it through ctypes."""
    import ctypes
    import os
    import subprocess
    import tempfile
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with tempfile.TemporaryDirectory() as tmp:
        lib = os.path.join(tmp, "portable_math.so")
        subprocess.run(["cc", "-O2", "-ffp-contract=off", "-fno-fast-math", "-shared", "-fPIC",
                        "-I", os.path.join(root, "src"), os.path.join(root, "src/common/portable_math.c"),
                        "-o", lib], check=True)
        c = ctypes.CDLL(lib)
        for f in (c.dt_log, c.dt_pow):
            f.restype = ctypes.c_double
        c.dt_log.argtypes = [ctypes.c_double]
        c.dt_pow.argtypes = [ctypes.c_double, ctypes.c_double]
        stats = {}
        for where, kind, x, y in cases(scale):
            got = c.dt_log(x) if kind == "log" else c.dt_pow(x, y)
            err = ulps(got, exact_value(kind, x, y))
            count, worst, above = stats.get((kind, where), (0, 0.0, 0))
            stats[(kind, where)] = (count + 1, max(worst, err), above + (err > 0.5))
    for (kind, where), (count, worst, above) in stats.items():
        print(f"{kind:4} {where:16} {count:8} cases  max {worst:.5f} ulp  not correctly rounded: {above}")


if __name__ == "__main__":
    command = sys.argv[1]
    if command == "measure":
        measure(int(sys.argv[2]) if len(sys.argv) > 2 else 10)
    else:
        {"tables": tables, "reference": reference}[command]()
