"""The generated Jacobian (compile/forward.py) against truths made here: an orifice filling a volume
differentiated by hand, central differences of the rhs on every bundled circuit (every effect
switched on too), and the integrator's rhs calls a step as a machine grows."""
from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from hydrolib.api import load_model
from hydrolib.compile import compiler, csolver, forward
from hydrolib.errors import HydroWarning
from hydrolib.solve.simulate import default_t_end, input_table, simulate

from .machines import machine_yaml

ROOT = Path(__file__).resolve().parents[1]
CIRCUITS = sorted((ROOT / "circuits").glob("*.yaml"))


def exact(mod, t, y, th, tab):
    n = y.size
    jac, ft = np.zeros(n * n), np.zeros(n)
    mod.jac_exact(t, y.copy(), th, tab, jac, ft)
    return jac.reshape(n, n), ft


def test_an_orifice_filling_a_volume_has_the_jacobian_worked_out_by_hand():
    """dp/dt = β/V · Cv · x/(x² + Δp_t²)^¼ with x = p_s − p (eq. 4, 6, 7), so
    ∂(dp/dt)/∂p = −β/V · Cv · (x²/2 + Δp_t²)/(x² + Δp_t²)^(5/4): in the turbulent region and in
    the laminar one around p_s."""
    model, values = load_model(str(ROOT / "circuits" / "orifice_volume.yaml"), {})
    mod = model.module(compiled=False)
    th = model.theta(values)
    tab = input_table(model, th, None)
    beta, volume, ps, dpt = 1.0e9, 2e-3, 100e5, 0.2e5
    cv = (10e-3 / 60) / math.sqrt(10e5)
    assert mod.EXACT_JAC == 1
    for p in (0.0, 50e5, 99.9e5, 100e5, 100.05e5, 130e5):
        x = ps - p
        want = -beta / volume * cv * (0.5 * x * x + dpt * dpt) / (x * x + dpt * dpt) ** 1.25
        jac, ft = exact(mod, 0.3, np.array([p]), th, tab)
        assert jac[0, 0] == pytest.approx(want, rel=1e-9)
        assert ft[0] == 0.0                      # nothing in it depends on time


def _differences(mod, t, y, th, tab, j, h):
    """Column j by central differences, and by the one-sided ones of second order on either side
    (Fornberg's three-point formulas): on a kink the exact side is one of those."""
    n = y.size
    f = {}
    for k in (-2, -1, 0, 1, 2):
        out = np.zeros(n)
        if j < n:
            yk = y.copy()
            yk[j] += k * h
            mod.deriv(t, yk, th, tab, out)
        else:
            mod.deriv(t + k * h, y, th, tab, out)
        f[k] = out
    cen = (f[1] - f[-1]) / (2 * h)
    fwd = (-3 * f[0] + 4 * f[1] - f[2]) / (2 * h)
    bwd = (3 * f[0] - 4 * f[-1] + f[-2]) / (2 * h)
    noise = 1e3 * np.finfo(float).eps * np.max(np.abs([f[k] for k in f]), axis=0) / h   # rounding
    return cen, fwd, bwd, noise


def _compare(model, mod, t, y, th, tab) -> tuple[int, int, list]:
    """Entries compared, entries off, and the worst of those. Where the two one-sided differences
    disagree the point is on a kink (a min, a max, a branch): the exact value must then equal one
    side's, as forward.py takes the side Python's comparison picks."""
    n = y.size
    jac, ft = exact(mod, t, y, th, tab)
    seen, off = 0, []
    for j in range(n + 1):
        scale = max(abs(y[j]), model.layout.typical[j]) if j < n else max(abs(t), 1.0)
        cen, fwd, bwd, noise = _differences(mod, t, y, th, tab, j, 1e-6 * scale)
        got = jac[:, j] if j < n else ft
        for i in range(n):
            size = max(abs(cen[i]), abs(got[i]), abs(fwd[i]), abs(bwd[i]))
            if size < max(1e-12, noise[i]):      # zero, as far as the differences can tell
                continue
            seen += 1
            row = np.max(np.abs(jac[i])) if j < n else 0.0
            kink = abs(fwd[i] - bwd[i]) > 1e-4 * size + noise[i]
            err = min(abs(got[i] - x) for x in ((fwd[i], bwd[i]) if kink else (cen[i],))) / max(size, 1e-6 * row)
            err = err if err * size > noise[i] else 0.0
            if err > 1e-4:
                off.append((err, model.layout.states[i], model.layout.states[j] if j < n else "t", t))
    return seen, len(off), off


@pytest.mark.parametrize("path", CIRCUITS, ids=lambda p: p.stem)
def test_the_jacobian_equals_central_differences_on_every_bundled_circuit(path):
    """At twelve states along each circuit's own run, as declared, with every effect switched on
    (their code is in the rhs, gated by its switch), and with its inputs driven by data (∂f/∂t
    through the table's interpolation)."""
    model, values = load_model(str(path), {})
    if model.n_states == 0:
        pytest.skip("no states")
    mod = model.module(compiled=False)
    assert mod.EXACT_JAC == 1, "every bundled circuit's rhs is within forward.py's rules"
    sol = simulate(model, min(2.0, default_t_end(model)), values)
    th = sol.theta
    tab = input_table(model, th, None)
    effects_on = th.copy()
    for name, k in model.layout.param_index.items():
        if name.endswith(".on") and not name.startswith("input."):
            effects_on[k] = 1.0
    cases = [(th, tab), (effects_on, tab)]
    if model.layout.inputs:    # and driven by data: its own run's signals, sampled every 5 ms
        data = {name: (sol.t[::5], sol[name][::5] * (1.0 + 0.1 * np.sin(sol.t[::5]))) for name in model.layout.inputs}
        driven = th.copy()
        for _, flag in model.layout.inputs.values():
            driven[flag] = 1.0
        cases.append((driven, input_table(model, driven, data)))
    seen = off = 0
    worst = []
    for k in np.linspace(1, sol.t.size - 2, 12).astype(int):
        for theta, table in cases:
            t = sol.t[k] + 0.0013          # between the data's samples
            s, o, w = _compare(model, mod, t, sol.y[k].copy(), theta, table)
            seen, off, worst = seen + s, off + o, worst + w
    assert seen > 0
    assert off == 0, f"{off} of {seen} entries off, worst {max(worst)}"


def test_rhs_calls_a_step_do_not_grow_with_the_machine(tmp_path, monkeypatch):
    """n functions on one LS pump couple every section through the pump and LS lines: the coloured
    differences need more calls as sections are added, the generated Jacobian none (a step's six
    stages and the accepted step's derivative, fewer on a rejected one)."""
    calls = {}
    for how in ("differences", "exact"):
        monkeypatch.setenv("HYDRO_JACOBIAN", how)
        for n in (2, 6):
            path = tmp_path / f"machine_{n}.yaml"
            path.write_text(machine_yaml(n))
            model, values = load_model(str(path), {})
            st = simulate(model, 3.0, values).stats
            calls[how, n] = st["rhs_evals"] / (st["steps"] + st["rejected"])
    assert calls["differences", 6] > 1.3 * calls["differences", 2]        # the colours grow
    assert calls["exact", 6] == pytest.approx(calls["exact", 2], rel=0.1)
    assert calls["exact", 6] <= 6.0


def test_a_rhs_outside_the_rules_keeps_the_differences_and_says_so_once(monkeypatch):
    def refuse(*_):
        raise forward.NotDifferentiable("a kernel called in a while loop's test")
    monkeypatch.setattr(forward, "jacobian_source", refuse)
    monkeypatch.setattr(csolver, "_SAID", set())
    spec_path = str(ROOT / "circuits" / "orifice_volume.yaml")
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        for _ in range(2):
            from hydrolib.read.circuit import load_circuit
            source = compiler.compile_circuit(load_circuit(spec_path)).source
    ours = [w for w in said if issubclass(w.category, HydroWarning)]
    assert len(ours) == 1 and "taken by differences" in str(ours[0].message) and "while loop" in str(ours[0].message)
    assert "EXACT_JAC = 0" in source


@pytest.mark.skipif(csolver.compiler() is None, reason="needs a C compiler")
def test_a_cached_library_is_found_without_making_the_jacobians_code(monkeypatch):
    """The Jacobian's code is made only when a library is built: a run whose library is cached
    finds it by the rest of the text (and forward.py), and the text made later is the same."""
    from hydrolib.read.circuit import load_circuit
    spec_path = str(ROOT / "circuits" / "crane.yaml")
    first = compiler.compile_circuit(load_circuit(spec_path))
    first.integrator(True)                                   # built, or found, once
    text = first.source
    made = []
    real = forward.jacobian_source
    monkeypatch.setattr(forward, "jacobian_source", lambda *a: made.append(1) or real(*a))
    again = compiler.compile_circuit(load_circuit(spec_path))
    assert again.integrator(True).__name__ == "hydro_c" and not made
    assert again.source == text and made == [1]
    # the name follows what the Jacobian's code is made from
    monkeypatch.setenv("HYDRO_JACOBIAN", "differences")
    assert compiler.compile_circuit(load_circuit(spec_path)).source_key != again.source_key


@pytest.mark.skipif(csolver.compiler() is None, reason="needs a C compiler")
def test_a_source_given_as_a_function_names_its_library_by_its_text():
    """csolver.load takes the text or a function that makes it; without a key, the function's
    text names the library, so both forms find the same one."""
    from hydrolib.read.circuit import load_circuit
    model = compiler.compile_circuit(load_circuit(str(ROOT / "circuits" / "orifice_volume.yaml")))
    n, n_rec = model.n_states, len(model.layout.records)
    by_text = csolver.load(model.source, n, n_rec)
    by_function = csolver.load(lambda: model.source, n, n_rec)
    assert by_text is not None and by_function.path == by_text.path


def test_kernel_derivatives_cover_branches_loops_and_nested_kernels():
    """The forward mode of a kernel with a branch, a loop, a nested kernel call and a power,
    against its derivatives worked out by hand."""
    from hydrolib.smooth_laws import signed_sqrt

    def nested(x, a):
        s = 0.0
        for i in range(3):
            s += x * a
        if x > 1.0:
            s = s + signed_sqrt(x, 0.1) ** 2.0
        return s, a * x * x

    derivs = forward.KernelDerivatives([nested, signed_sqrt])
    name = derivs.need("nested", (True, True))
    ns = {"math": math, "signed_sqrt": signed_sqrt}
    exec(derivs.source().replace("@jit\n", ""), ns)   # noqa: S102 - the text forward.py made here
    for x, a in ((0.5, 2.0), (3.0, 0.7)):
        s, q, ds_dx, ds_da, dq_dx, dq_da = ns[name](x, a)
        r = x / (x * x + 0.01) ** 0.25
        dr = (0.5 * x * x + 0.01) / (x * x + 0.01) ** 1.25
        assert ds_dx == pytest.approx(3 * a + (2 * r * dr if x > 1.0 else 0.0), rel=1e-12)
        assert ds_da == pytest.approx(3 * x, rel=1e-12)
        assert (dq_dx, dq_da) == (pytest.approx(2 * a * x), pytest.approx(x * x))
        assert (s, q) == nested(x, a)
