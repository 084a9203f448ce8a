"""Every non-smooth law regularised once, here (the paper's eq. 4, 8, 12-13 need them).

Plain float functions with no globals but each other and `math`: the compiler copies their source
into the generated module, so the same text runs as Python or is compiled by numba.
"""
import math


def signed_sqrt(dp, dp_t):
    """sign(dp)·sqrt|dp| with a laminar region below dp_t [Pa]: dp / (dp² + dp_t²)^(1/4) (eq. 4)."""
    return dp / math.sqrt(math.sqrt(dp * dp + dp_t * dp_t))


def metered_flow(xi, cv, dp, dp_t):
    """Flow [m³/s] through an orifice at opening ξ: Q = ξ·Cv·√Δp (eq. 4), laminar below dp_t."""
    return xi * cv * signed_sqrt(dp, dp_t)


def clip01(x):
    """A relative opening ξ limited to [0, 1] (eq. 4)."""
    return min(1.0, max(0.0, x))


def sat(x, x0):
    """clip(x/x0, -1, 1): the friction direction of eq. 8 written as one expression."""
    return min(1.0, max(-1.0, x / x0))


def pwl(x, v, a, n):
    """Piecewise-linear opening table, clamped at both ends (a spool edge of Fig. 6).

    The n breakpoints are v[a:a+n] and their values v[a+n:a+2n]. Offsets, not slices: a slice is
    a new array object with a reference count, and eight of them cost half of a crane rhs call.
    """
    if x <= v[a]:
        return v[a + n]
    for i in range(1, n):
        if x <= v[a + i]:
            w = (x - v[a + i - 1]) / (v[a + i] - v[a + i - 1])
            return v[a + n + i - 1] + w * (v[a + n + i] - v[a + n + i - 1])
    return v[a + 2 * n - 1]


def pwl_long(x, v, a, n):
    """pwl for a long table (a duty cycle of many points): the bracket by bisection, log2 n steps
    instead of n, then the same interpolation as pwl (the same numbers where pwl's walk finds the
    same bracket, which it always does: the first breakpoint at or above x)."""
    if x <= v[a]:
        return v[a + n]
    if x > v[a + n - 1]:
        return v[a + 2 * n - 1]
    lo = 0
    hi = n - 1
    while hi - lo > 1:       # v[a + lo] < x <= v[a + hi]
        mid = math.floor((lo + hi) * 0.5)   # exact: a half of a sum of two small integers
        if x <= v[a + mid]:
            hi = mid
        else:
            lo = mid
    w = (x - v[a + hi - 1]) / (v[a + hi] - v[a + hi - 1])
    return v[a + n + hi - 1] + w * (v[a + n + hi] - v[a + n + hi - 1])


def table_bracket(t, tab):
    """Where time t falls among a data table's samples tab[0] (increasing): (lo, w) with
    tab[0, lo] <= t < tab[0, lo + 1] and w the fraction of that interval; (0, 0) before the first
    sample and (n - 1, 0) after the last, where the inputs are held, as np.interp does.

    Found once per call for every input (table_lerp). Row 1 is the table's lookup index
    (simulate.lookup_row): for each of n equal cells of the time span, the last sample at or
    before the cell's start. From there a walk of a sample or two finds the bracket, where a
    binary search over a data file's 10 000 samples cost most of a static model's call. The walk
    checks both ways, so a stale index costs time, never a wrong value.
    """
    n = tab.shape[1]
    if n < 2 or t <= tab[0, 0]:
        return 0, 0.0
    if t >= tab[0, n - 1]:
        return n - 1, 0.0
    c = min(int((t - tab[0, 0]) / (tab[0, n - 1] - tab[0, 0]) * n), n - 1)
    lo = min(max(int(tab[1, c]), 0), n - 2)
    while tab[0, lo + 1] <= t:
        lo += 1
    while tab[0, lo] > t:
        lo -= 1
    return lo, (t - tab[0, lo]) / (tab[0, lo + 1] - tab[0, lo])


def table_lerp(tab, row, lo, w):
    """Row `row` of a data table at the bracket (lo, w) of table_bracket: linear between samples.
    At w = 0 the sample itself, exactly (also the held last sample, which has no right neighbour)."""
    if w == 0.0:
        return tab[row, lo]
    return tab[row, lo] + w * (tab[row, lo + 1] - tab[row, lo])


def follow_band(target, current, band):
    """Hysteresis: the output moves only when the target leaves a band of ±band/2 around it."""
    half = 0.5 * band
    if target > current + half:
        return target - half
    if target < current - half:
        return target + half
    return current
