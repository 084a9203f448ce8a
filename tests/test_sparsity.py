"""The coloured Jacobian: its structural pattern is never too sparse, and it equals the dense one."""
import numpy as np

from hydrolib.simulate import input_table
from hydrolib.sparsity import color_columns, jacobian_pattern


def dense_fd(mod, t, y, th, tab, n_rec):
    n = y.size
    f0, tmp, rec = np.empty(n), np.empty(n), np.empty(n_rec)
    mod.rhs(t, y, th, tab, f0, rec)
    jac = np.zeros((n, n + 1))
    for j in range(n + 1):
        yj, tj = y.copy(), t
        d = 1.5e-8 * max(abs(y[j]) if j < n else abs(t), 1e-6 if j < n else 1.0)
        if j < n:
            yj[j] += d
        else:
            tj += d
        mod.rhs(tj, yj, th, tab, tmp, rec)
        jac[:, j] = (tmp - f0) / d
    return jac


def test_pattern_covers_every_dependency_along_the_cycle(crane, crane_runs):
    mod = crane.module(False)
    sol = crane_runs["psi3"]
    pattern = mod.JAC_PATTERN
    assert pattern.shape == (crane.n_states, crane.n_states + 1)
    assert not pattern.all(), "the crane's Jacobian is sparse; a dense pattern means the analysis gave up"
    tab = input_table(crane, sol.theta.copy(), None)
    for k in range(0, sol.t.size, 997):
        jac = dense_fd(mod, sol.t[k], sol.y[k].copy(), sol.theta, tab, mod.N_REC)
        assert not (np.abs(jac) > 0)[~pattern].any(), f"a dependency outside the pattern at t={sol.t[k]}"


def test_colored_jacobian_equals_dense(crane, crane_runs):
    mod = crane.module(False)
    sol = crane_runs["psi1.5"]
    n = crane.n_states
    k = sol.t.size // 2
    t, y = sol.t[k], sol.y[k].copy()
    tab = input_table(crane, sol.theta.copy(), None)
    f0, tmp, rec = np.empty(n), np.empty(n), np.empty(mod.N_REC)
    mod.rhs(t, y, sol.theta, tab, f0, rec)
    jac, ft = np.empty((n, n)), np.empty(n)
    typ = np.array(crane.layout.typical)
    calls = mod.jacobian(t, y, f0, sol.theta, tab, typ, jac, ft, tmp, rec, np.empty(2 * n + 2))
    assert calls < n + 1
    assert np.allclose(y, sol.y[k])  # state restored
    ref = np.zeros((n, n + 1))
    for j in range(n + 1):  # the same steps, one column at a time
        yj, tj = y.copy(), t
        if j < n:
            d = 1.5e-8 * max(abs(y[j]), typ[j]); yj[j] += d
        else:
            d = 1.5e-8 * max(abs(t), 1.0); tj += d
        mod.rhs(tj, yj, sol.theta, tab, tmp, rec)
        ref[:, j] = (tmp - f0) / d
    assert np.allclose(np.c_[jac, ft], ref, rtol=1e-12, atol=0)


def test_greedy_coloring_keeps_rows_disjoint():
    rng = np.random.default_rng(1)
    for _ in range(50):
        pattern = rng.random((8, 9)) < 0.3
        color = color_columns(pattern)
        for c in set(color):
            rows = pattern[:, color == c].sum(axis=1)
            assert rows.max() <= 1


def test_pattern_of_a_small_body():
    body = ["a = y[0] * 2.0", "b, c = f(a, th[3])", "dy[0] = b", "dy[1] = y[1] + t", "rec[0] = y[2]",
            "dy[2] = 0.0"]
    p = jacobian_pattern(body, 3)
    assert p.tolist() == [[True, False, False, False], [False, True, False, True], [False] * 4]
    assert jacobian_pattern(["dy[0] = y[k]"], 1).all()  # an index it cannot read: dense, never wrong
