"""Every registered kernel in C is its Python self, over the inputs the circuits give it.

The kernels' ranges are declared by the circuits that use them: each bundled and test circuit is
run, and every kernel's arguments are recorded at 30 states along the run (its plain-Python
module, every call intercepted, nested ones too). Hypothesis then draws each float argument
anywhere in its recorded range (and 10 % beyond), the integer ones (offsets, sizes, indices) and
the arrays (tables) as a recorded call gave them, and the C that ctranslate.py writes must return
the same numbers as Python, bit for bit. A kernel no circuit calls draws its arguments from
±1e6 (one with an array cannot be drawn, and is named by the coverage test).
"""
from __future__ import annotations

import ctypes
import math
import subprocess
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from hydrolib.api import load_model
from hydrolib.compile.compiler import compile_circuit
from hydrolib.compile.csolver import FLAGS, compiler
from hydrolib.compile.ctranslate import (
    _propagate,
    arrays_of,
    returns_of,
    translate_functions,
)
from hydrolib.solve.simulate import default_t_end, input_table, simulate

ROOT = Path(__file__).resolve().parents[1]
CIRCUITS = sorted((ROOT / "circuits").glob("*.yaml")) + sorted((ROOT / "tests" / "circuits").glob("ls_*.yaml"))
KEEP = 300    # recorded calls kept per kernel


def registered() -> dict:
    import hydrolib.components  # noqa: F401  (fills the registry)
    from hydrolib.compile.compiler import SHARED_KERNELS
    from hydrolib.component import REGISTRY
    out = {fn.__name__: fn for fn in SHARED_KERNELS}
    for cls in REGISTRY.values():
        out.update({fn.__name__: fn for fn in cls.kernels})
    return out


def module_constants() -> dict:
    """The scalar constants a generated module defines (P_ATM, ...), read from one."""
    import ast
    model, _ = load_model(str(ROOT / "circuits" / "orifice_volume.yaml"), {})
    return {n.targets[0].id: float(n.value.value) for n in ast.parse(model.source).body
            if isinstance(n, ast.Assign) and isinstance(n.targets[0], ast.Name) and isinstance(n.value, ast.Constant)
            and isinstance(n.value.value, (int, float)) and not isinstance(n.value.value, bool)}


# a command profile longer than a walk's table (signals.PROFILE_POINTS): its bisection kernel
LONG_PROFILE = """name: long_profile
fluid: {bulk_modulus: 1.0e9 Pa}
components:
  supply: {type: supply, pressure: 100 bar}
  tank: {type: tank}
  fcv: {type: flow_control_valve, flow_setting: 20 l/min}
  hose: {type: volume, volume: 1 l}
  drain: {type: orifice, nominal_flow: 20 l/min, nominal_pressure_drop: 50 bar}
  u: {type: profile, points: [POINTS]}
connections:
  inlet: [supply.p, fcv.inlet]
  node: [fcv.outlet, hose.a, drain.a]
  back: [drain.b, tank.t]
  cmd: [u.out, fcv.command]
metrics: {t_end: 2 s}
""".replace("POINTS", ", ".join(f"[{0.01 * k:.2f} s, {0.5 + 0.4 * math.sin(0.3 * k):.4f}]" for k in range(200)))


def _record(calls: dict, tmp: Path) -> None:
    """Every kernel call of every circuit's rhs at states along its own run (its inputs driven by
    data too)."""
    (tmp / "long_profile.yaml").write_text(LONG_PROFILE)
    for path in [*CIRCUITS, tmp / "long_profile.yaml"]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model, values = load_model(str(path), {})
            if model.n_states == 0:
                continue
            sol = simulate(model, min(2.0, default_t_end(model)), values)
        # and with every effect's code in and switched on (the calibration's candidates and sums)
        spec = model.spec
        effects = frozenset(f"{c.name}.{e.name}" for c in [spec.fluid, *spec.components.values()] for e in c.effects)
        full = compile_circuit(spec, emit=effects)
        on = sol.theta.copy()
        for name, k in full.layout.param_index.items():
            if name.endswith(".on") and not name.startswith("input."):
                on[k] = 1.0
        cases = [(model, sol.theta, None), (full, on, None)]
        if model.layout.inputs:   # driven by data: its own run's signals, sampled every 5 ms
            data = {n: (sol.t[::5], sol[n][::5]) for n in model.layout.inputs}
            driven = sol.theta.copy()
            for _, flag in model.layout.inputs.values():
                driven[flag] = 1.0
            cases.append((model, driven, data))
        for m, theta, data in cases:
            _record_states(calls, m, sol, theta, data)


def _record_states(calls: dict, model, sol, theta, data) -> None:
    mod = model.module(compiled=False)
    tab = input_table(model, theta, data)
    names = [n for n in registered() if callable(getattr(mod, n, None))]
    original = {n: getattr(mod, n) for n in names}

    def spy(name):
        fn = original[name]

        def recorded(*args):
            got = calls.setdefault(name, [])
            if len(got) < KEEP:
                got.append(args)
            return fn(*args)
        return recorded
    for n in names:
        setattr(mod, n, spy(n))
    try:
        dy = np.zeros(model.n_states)
        for k in np.linspace(0, sol.t.size - 1, 30).astype(int):
            mod.deriv(sol.t[k], sol.y[k].copy(), theta, tab, dy)
    finally:
        for n in names:
            setattr(mod, n, original[n])


class CKernels:
    """Every registered kernel in one C library, each behind a wrapper of one signature:
    w_NAME(scalars, arrays, columns, out)."""

    def __init__(self, kernels: dict, folder: Path):
        import ast
        import inspect
        import textwrap
        trees = {n: ast.parse(textwrap.dedent(inspect.getsource(fn))).body[0] for n, fn in kernels.items()}
        self.arrays = _propagate(list(trees.values()), {n: arrays_of(t) for n, t in trees.items()})
        self.params = {n: [a.arg for a in t.args.args] for n, t in trees.items()}
        self.n_out = {n: returns_of(t) for n, t in trees.items()}
        wrappers = []
        for n in kernels:
            args, i, j = [], 0, 0
            for p in self.params[n]:
                if p in self.arrays[n]:
                    args += [f"arr[{j}]"] + ([f"cols[{j}]"] if p == "tab" else [])
                    j += 1
                else:
                    args.append(f"s[{i}]")
                    i += 1
            k = self.n_out[n]
            call = f"out[0] = k_{n}({', '.join(args)});" if k == 1 else \
                f"k_{n}({', '.join(args + [f'&out[{m}]' for m in range(k)])});"
            wrappers.append(f"void w_{n}(const double *s, const double **arr, const long *cols, double *out) "
                            f"{{ {call} }}")
        # the generated module's constants the kernels read (compiler.generate writes them)
        consts = "".join(f"static const double {k} = {v!r};\n" for k, v in module_constants().items())
        text = "#include <math.h>\n" + consts + translate_functions(list(kernels.values())) + "\n" + \
            "\n".join(wrappers) + "\n"
        src, lib = folder / "kernels.c", folder / "kernels.so"
        src.write_text(text)
        subprocess.run([compiler(), *FLAGS, str(src), "-o", str(lib), "-lm"], check=True, capture_output=True)
        self.lib = ctypes.CDLL(str(lib))

    def __call__(self, name: str, args) -> tuple:
        scalars, arrays, cols = [], [], []
        for p, a in zip(self.params[name], args):
            if p in self.arrays[name]:
                a = np.ascontiguousarray(a, dtype=float)
                arrays.append(a)
                cols.append(a.shape[1] if a.ndim == 2 else a.size)
            else:
                scalars.append(float(a))
        s = (ctypes.c_double * max(1, len(scalars)))(*scalars)
        ptrs = (ctypes.POINTER(ctypes.c_double) * max(1, len(arrays)))(
            *[a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in arrays])
        c = (ctypes.c_long * max(1, len(cols)))(*cols)
        out = (ctypes.c_double * self.n_out[name])()
        getattr(self.lib, f"w_{name}")(s, ptrs, c, out)
        return tuple(out)


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    if compiler() is None:
        pytest.skip("no C compiler")
    calls: dict = {}
    _record(calls, tmp_path_factory.mktemp("circuits"))
    kernels = registered()
    return World((calls, kernels, CKernels(kernels, tmp_path_factory.mktemp("kernels_c"))))


class World(tuple):
    def __repr__(self):
        return f"<{len(self[0])} kernels recorded>"


def test_the_circuits_declare_the_ranges_of_nearly_every_kernel(world):
    """What the bundled and test circuits call: every kernel but those of parts no circuit uses,
    which draw from the generic range; none of those takes an array."""
    calls, kernels, c = world
    unrecorded = sorted(set(kernels) - set(calls))
    assert len(calls) >= 0.7 * len(kernels), unrecorded
    assert not [n for n in unrecorded if c.arrays[n]], unrecorded


def _same(a, b) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


@settings(max_examples=400, deadline=None, suppress_health_check=list(HealthCheck))
@given(data=st.data())
def test_every_kernel_in_c_returns_what_python_returns(world, data):
    calls, kernels, c = world
    name = data.draw(st.sampled_from(sorted(kernels)), label="kernel")
    fn = kernels[name]
    seen = calls.get(name)
    params = c.params[name]
    if seen:
        base = list(seen[data.draw(st.integers(0, len(seen) - 1), label="recorded call")])
        for i, p in enumerate(params):
            if p in c.arrays[name]:
                continue
            vals = np.array([float(s[i]) for s in seen])
            if np.all(vals == np.round(vals)) or vals.min() == vals.max():
                continue    # an integer (an offset, a size, a choice) or a constant: as recorded
            lo, hi = vals.min(), vals.max()
            pad = 0.1 * (hi - lo)
            base[i] = data.draw(st.floats(lo - pad, hi + pad, allow_nan=False), label=p)
    else:
        assume(not c.arrays[name])      # no circuit gives it a table (the coverage test names these)
        base = [data.draw(st.floats(-1e6, 1e6, allow_nan=False), label=p) for p in params]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            want = fn(*base)
    except (ValueError, ZeroDivisionError, OverflowError, IndexError):
        assume(False)    # outside the kernel's domain in Python (a table read past its end, a root of
        # a negative): what C gives there is not a meaning, and C is not called
    want = want if isinstance(want, tuple) else (want,)
    got = c(name, base)
    shown = [a if np.ndim(a) == 0 else f"array{np.shape(a)}" for a in base]
    assert all(_same(float(w), g) for w, g in zip(want, got)), (name, shown, want, got)
