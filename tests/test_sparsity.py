"""The coloured Jacobian: its structural pattern is never too sparse, and it equals the dense one."""
import numpy as np
import pytest

from hydrolib.solve.simulate import input_table, simulate
from hydrolib.compile.sparsity import jacobian_pattern, runtime_pattern


def structure(mod, th, n):
    """The integrator's pattern (n × (n + 1), flat in its buffers) and colouring, as arrays."""
    pattern, used = np.empty(n * (n + 1), dtype=np.uint8), np.empty(n * (n + 1), dtype=np.uint8)
    color, order, count = (np.empty(n + 1, dtype=np.int64) for _ in range(3))
    n_color = mod.jacobian_structure(th, pattern, color, order, count, used)
    return pattern.reshape(n, n + 1).astype(bool), color, n_color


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


@pytest.mark.parametrize("effect", [None, "line_volume.resistance", "cbv.hysteresis"])
def test_pattern_covers_every_dependency_along_the_cycle(crane, crane_runs, effect):
    """With an effect off and with it on: the runtime pattern holds every nonzero of a dense FD."""
    mod = crane.module(False)
    sol = crane_runs["psi3"] if effect is None else simulate(crane, values={"psi": 3.0, f"{effect}.on": 1.0})
    n = crane.n_states
    pattern, color, n_color = structure(mod, sol.theta, n)
    assert not pattern.all() and n_color < n + 1
    for c in range(n_color):   # columns of one colour share no row
        assert pattern[:, color == c].sum(axis=1).max() <= 1
    tab = input_table(crane, sol.theta.copy(), None)
    for k in range(0, sol.t.size, 997):
        jac = dense_fd(mod, sol.t[k], sol.y[k].copy(), sol.theta, tab, mod.N_REC)
        assert not (np.abs(jac) > 0)[~pattern].any(), f"a dependency outside the pattern at t={sol.t[k]}"


def test_a_dormant_effect_costs_no_colour(crane):
    """The line's end pressure feeds the CBV only while its resistance is on."""
    mod = crane.module(True)
    n, lay = crane.n_states, crane.layout
    end = lay.state_index["line_volume.end_pressure"]
    off, _, _ = structure(mod, crane.theta(), n)
    on, _, _ = structure(mod, crane.theta({"line_volume.resistance.on": 1.0}), n)
    cbv_row = lay.state_index["piston_side.p"]
    assert not off[cbv_row, end] and on[cbv_row, end]


def test_dormant_cbv_hysteresis_costs_no_colour(crane):
    """The CBV's memory state feeds the flows only while hysteresis is on: off, it shares a colour."""
    mod = crane.module(True)
    n, lay = crane.n_states, crane.layout
    mem, load = lay.state_index["cbv.opening_memory"], lay.state_index["piston_side.p"]
    off, _, c_off = structure(mod, crane.theta(), n)
    on, _, c_on = structure(mod, crane.theta({"cbv.hysteresis.on": 1.0}), n)
    assert not off[load, mem] and on[load, mem]
    assert c_off < c_on


def test_colored_jacobian_equals_dense(crane, crane_runs):
    mod = crane.module(False)
    sol = crane_runs["psi1.5"]
    n = crane.n_states
    k = sol.t.size // 2
    t, y = sol.t[k], sol.y[k].copy()
    tab = input_table(crane, sol.theta.copy(), None)
    f0, tmp, rec = np.empty(n), np.empty(n), np.empty(mod.N_REC)
    mod.rhs(t, y, sol.theta, tab, f0, rec)
    jac, ft = np.empty(n * n), np.empty(n)
    typ = np.array(crane.layout.typical)
    pattern, color, n_color = structure(mod, sol.theta, n)
    col_ptr, col_row = np.empty(n + 2, dtype=np.int64), np.empty(n * (n + 1), dtype=np.int64)
    mod.pattern_columns(pattern.ravel().astype(np.uint8), col_ptr, col_row)
    jac[:], ft[:] = 0.0, 0.0   # the integrator's: entries outside the pattern stay zero
    calls = mod.jacobian(t, y, f0, sol.theta, tab, typ, jac, ft, tmp, np.empty(2 * (n + 1)), col_ptr, col_row,
                         color, n_color)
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
    assert np.allclose(np.c_[jac.reshape(n, n), ft], ref, rtol=1e-12, atol=0)


def test_pattern_of_a_small_body():
    body = ["a = y[0] * 2.0", "b, c = f(a, th[3])", "dy[0] = b", "dy[1] = y[1] + t", "rec[0] = y[2]",
            "dy[2] = 0.0"]
    base, gates = jacobian_pattern(body, 3)
    assert base.tolist() == [[True, False, False, False], [False, True, False, True], [False] * 4] and gates == []
    base, _ = jacobian_pattern(["dy[0] = y[k]"], 1)
    assert base.all()  # an index it cannot read: dense, never wrong
    gated = ["p = th[5] * y[1] + (1.0 - th[5]) * y[0]", "dy[0] = p", "dy[1] = th[5] * (y[0] - p)"]
    base, gates = jacobian_pattern(gated, 2, frozenset({5}))
    assert base.tolist() == [[False] * 3, [False] * 3]       # every dependency is gated by switch 5
    extra = {on: pat for _, on, pat in gates}
    assert extra[True].tolist() == [[False, True, False], [True, True, False]]
    assert extra[False].tolist() == [[True, False, False], [False, False, False]]  # dy[1] is 0 when off
    assert runtime_pattern(base, gates, np.array([0, 0, 0, 0, 0, 1.0]))[1].tolist() == [True, True, False]


def test_integrator_inverse_matches_numpy(crane):
    """The step's explicit inverse (Gauss-Jordan, sparse rows skipped) against numpy, and a
    singular matrix is reported, not divided by."""
    mod, n = crane.module(True), crane.n_states
    rng = np.random.default_rng(3)
    m = np.diag(rng.uniform(1, 1e6, n)) + rng.normal(size=(n, n)) * (rng.random((n, n)) < 0.3) * 1e3
    inv = np.empty(n * n)   # flat, row-major, as every array of the integrator
    assert mod.invert(m.ravel().copy(), inv)
    np.testing.assert_allclose(inv.reshape(n, n) @ m, np.eye(n), atol=1e-10)
    m[:, 2] = 0.0
    assert not mod.invert(m.ravel().copy(), inv)


def test_the_sparse_lu_structure_holds_every_entry_elimination_makes():
    """lu_structure's symbolic fill against a plain elimination written here: random patterns
    (a chain, a tree of blocks, scattered entries) filled with random values, eliminated without
    pivoting in the structure's order; every entry that comes out nonzero must be in the
    structure (a missed fill entry is a wrong factor: the loader crane took 80 % more steps)."""
    from hydrolib.compile.sparsity import lu_structure
    rng = np.random.default_rng(3)
    for n, density in ((12, 0.15), (30, 0.08), (40, 0.05), (60, 0.03)):
        for _ in range(5):
            pattern = rng.random((n, n)) < density
            pattern |= np.eye(n, k=1, dtype=bool) & (rng.random((n, n)) < 0.5)
            base = np.zeros((n, n + 1), bool)
            base[:, :n] = pattern
            lu = lu_structure(base, [])
            perm = lu["PERM"]
            a = np.where(pattern | np.eye(n, dtype=bool), rng.random((n, n)) + 0.1, 0.0)
            a[np.diag_indices(n)] += n          # dominant: no pivot is small, none is needed
            m = a[np.ix_(perm, perm)].copy()
            for k in range(n):                  # Gaussian elimination, no pivoting
                for i in range(k + 1, n):
                    if m[i, k] != 0.0:
                        f = m[i, k] / m[k, k]
                        m[i, k] = f
                        m[i, k + 1:] -= f * m[k, k + 1:]
            held = np.zeros((n, n), bool)
            for i in range(n):
                held[i, lu["LU_COL"][lu["LU_PTR"][i]:lu["LU_PTR"][i + 1]]] = True
            assert not np.any((m != 0.0) & ~held), (n, density)


def test_the_lu_structure_kept_on_disk_is_the_one_found_and_a_broken_file_is_found_again(tmp_path, monkeypatch):
    """A warm compile reads the structure from the cache instead of importing scipy.sparse; what it
    reads must be what it would find, and a truncated file (a run killed while writing) is found again."""
    from hydrolib.compile.sparsity import lu_structure, lu_structure_of
    monkeypatch.setenv("HYDRO_CACHE_DIR", str(tmp_path))
    rng = np.random.default_rng(7)
    base = np.zeros((20, 21), bool)
    base[:, :20] = rng.random((20, 20)) < 0.15
    found = lu_structure_of(base, [])
    first, again = lu_structure(base, []), lu_structure(base, [])
    files = list((tmp_path / "lu").glob("*.npz"))
    assert len(files) == 1
    files[0].write_bytes(files[0].read_bytes()[:40])          # truncated
    broken = lu_structure(base, [])
    for got in (first, again, broken):
        assert all(np.array_equal(got[k], found[k]) for k in found)
