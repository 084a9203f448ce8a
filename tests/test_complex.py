"""The Complex method on functions with known optima (continuous, constrained, discrete)."""
import numpy as np

from hydrolib.analyses.optimize import Complex


def test_quadratic_minimum_found():
    f = lambda x: (x[0] - 0.3) ** 2 + 2 * (x[1] + 0.2) ** 2  # noqa: E731
    res = Complex([(-1, 1), (-1, 1)], tol=1e-10, max_evaluations=400, seed=1).minimize(f)
    np.testing.assert_allclose(res.x, [0.3, -0.2], atol=1e-3)
    assert res.converged


def test_constrained_optimum_on_the_boundary():
    # minimum of x + y inside x² + y² ≤ 1 (implicit constraint penalised with e = 10) is at -1/√2;
    # the classic method finds it from 13-14 of 20 random starts here: require half
    f = lambda x: x[0] + x[1] if x @ x <= 1 else 10.0  # noqa: E731
    hits = sum(np.allclose(Complex([(-2, 2), (-2, 2)], tol=1e-8, max_evaluations=600, seed=s, penalty=10.0)
                           .minimize(f).x, [-2 ** -0.5] * 2, atol=0.03) for s in range(20))
    assert hits >= 10


def test_discrete_variable_evaluated_at_allowed_values():
    allowed = [1, 1.5, 2, 2.5, 3, 4, 5]
    f = lambda x: (x[0] - 2.4) ** 2 + (x[1] - 1.2e-6) ** 2 * 1e12  # noqa: E731
    hits = 0
    for seed in range(20):
        res = Complex([(1, 5), (0.5e-6, 2e-6)], discrete=[allowed, None], tol=1e-8, seed=seed).minimize(f)
        assert all(x[0] in allowed for x, _ in res.history)
        hits += res.x[0] == 2.5 and abs(res.x[1] - 1.2e-6) < 0.05e-6
    assert hits >= 10  # 13 of 20 measured


def test_outside_bounds_costs_the_penalty():
    calls = []
    f = lambda x: calls.append(x) or 0.5  # noqa: E731
    Complex([(0, 1)], max_evaluations=20, seed=0, tol=-1).minimize(f)
    assert all(0 <= x[0] <= 1 for x in calls)   # f itself never sees a point outside


def test_seed_reproducible_and_rf_option_runs():
    f = lambda x: (x[0] - 0.7) ** 2 + abs(x[1])  # noqa: E731
    a = Complex([(0, 1), (-1, 1)], seed=5).minimize(f)
    b = Complex([(0, 1), (-1, 1)], seed=5).minimize(f)
    assert a.f == b.f and len(a.history) == len(b.history)
    rf = Complex([(0, 1), (-1, 1)], seed=5, randomization=0.3, forgetting=0.3, tol=1e-8, max_evaluations=500).minimize(f)
    assert rf.f < 1e-2


def test_scan_then_complex_per_discrete_setting_finds_a_shallow_valley_at_a_cliff():
    """A discrete ψ whose values differ by a few thousandths along a valley that ends at a cliff in
    the continuous c (the crane's shape, eq. 34): the default search finds ψ = 2.5 and c at the
    cliff for every seed, where one random complex often settles on another ψ."""
    from types import SimpleNamespace

    from hydrolib.analyses.optimize.study import refine_from_scan

    allowed = [1, 1.5, 2, 2.5, 3, 4, 5]
    free = [SimpleNamespace(values=allowed, lo=1, hi=5), SimpleNamespace(values=None, lo=0.0, hi=1.0)]

    def e(x):
        psi, c = x
        return 1.0 if c < 0.13 else 0.002 + 0.001 * (psi - 2.5) ** 2 + 0.3 * (c - 0.13)

    for seed in range(10):
        runs, scanned = refine_from_scan(free, lambda xs: [e(x) for x in xs], dict(tol=1e-6, max_evaluations=200), seed)
        x, f = min([(r.x, r.f) for r in runs] + scanned, key=lambda xf: xf[1])
        assert x[0] == 2.5 and 0.13 <= x[1] < 0.135, (seed, x, f)


def _alone_and_batched(f, rand, discrete):
    """(f alone's result, with a batch evaluator's result, sizes of its batches, f's own calls)."""
    def make():
        return Complex([(-1, 1), (-1, 1)], discrete=discrete, randomization=rand, forgetting=rand, seed=3,
                       max_evaluations=120, tol=1e-6)
    batches, single = [], []

    def one(x):
        single.append(x)
        return f(x)

    def many(xs):
        batches.append(len(xs))
        return [f(x) for x in xs]
    return make().minimize(f), make().minimize(one, f_many=many), batches, single


def test_a_batch_evaluates_the_next_retraction_ahead_and_keeps_the_sequential_path():
    """With f_many, each reflection is evaluated with the retraction that would follow it (two
    simulations on two cores where the method waits for one, then maybe the other): the points,
    values and order of the history are those of f alone, classic and RF, continuous and discrete,
    and a point evaluated ahead whose turn never came is not in it."""
    f = lambda x: float((x[0] - 0.3) ** 2 + 3 * (x[1] + 0.2) ** 2 + 0.5 * np.sin(5 * x[0]))  # noqa: E731
    for rand, discrete in ((0.0, None), (0.3, None), (0.3, [None, list(np.linspace(-1, 1, 9))])):
        alone, both, batches, single = _alone_and_batched(f, rand, discrete)
        assert len(alone.history) == len(both.history) == 120
        assert all(np.array_equal(a, b) and u == v for (a, u), (b, v) in zip(alone.history, both.history))
        assert np.array_equal(alone.x, both.x) and alone.f == both.f
        # the speculation happened, in pairs, and took fewer rounds than one point a round
        pairs = batches[1:]
        assert pairs and all(n <= 2 for n in pairs)
        rounds = len(batches) + len(single)      # the start, the pairs, the points one at a time
        assert rounds < 0.9 * 120
