"""A compiled circuit: state and parameter layout, the generated module, names ↔ indices."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import codegen
from ..errors import HydroError


@dataclass
class Layout:
    states: list[str] = field(default_factory=list)
    state_quantity: list[str] = field(default_factory=list)
    atol: list[float] = field(default_factory=list)
    typical: list[float] = field(default_factory=list)
    state_index: dict[str, int] = field(default_factory=dict)
    theta0: list[float] = field(default_factory=list)
    theta_names: list[str] = field(default_factory=list)
    param_index: dict[str, int] = field(default_factory=dict)
    params: dict[str, object] = field(default_factory=dict)       # qualified name -> Param
    tables: dict[str, tuple[int, int]] = field(default_factory=dict)
    bindings: dict[str, list[str]] = field(default_factory=dict)  # circuit parameter -> qualified names
    inputs: dict[str, tuple[int, int]] = field(default_factory=dict)  # input -> (tab row, flag index)
    records: list[str] = field(default_factory=list)
    record_quantity: list[str] = field(default_factory=list)
    # the records the generated `outputs` writes (the declared outputs'): a batch that keeps
    # only these calls it instead of rhs (compiler.outputs_source)
    output_records: list[int] = field(default_factory=list)

    def add_state(self, name, quantity, atol, typical):
        self.state_index[name] = len(self.states)
        self.states.append(name)
        self.state_quantity.append(quantity)
        self.atol.append(atol)
        self.typical.append(typical)

    def _slot(self, name, value) -> int:
        self.param_index[name] = len(self.theta0)
        self.theta_names.append(name)
        self.theta0.append(float(value))
        return self.param_index[name]

    def add_param(self, name, value, param):
        self._slot(name, value)
        self.params[name] = param

    def add_switch(self, name, on: bool):
        self._slot(name, 1.0 if on else 0.0)

    def add_table(self, name, size, xs, ys):
        xs, ys = list(xs), list(ys)
        while len(xs) < size:  # pad beyond the last point: np.interp-like clamping keeps the end value
            xs.append(xs[-1] + 1.0 + len(xs))
            ys.append(ys[-1])
        start = len(self.theta0)
        for i, v in enumerate(xs + ys):
            self._slot(f"{name}[{i}]", v)
        self.tables[name] = (start, size)

    def bind(self, cparam, qualified):
        self.bindings.setdefault(cparam, []).append(qualified)

    def targets(self, name) -> list[str]:
        """The qualified parameters a name sets: a circuit parameter's bindings, or itself ([] if neither)."""
        return self.bindings.get(name, [name] if name in self.param_index else [])

    def add_input(self, name):
        # rows of the input table: 0 time, 1 its lookup index (smooth_laws.table_bracket), then the inputs
        self.inputs[name] = (len(self.inputs) + 2, self._slot(f"input.{name}.on", 0.0))

    def add_record(self, name, quantity) -> int:
        if name in self.records:
            raise RuntimeError(f"recorded twice: {name}")
        self.records.append(name)
        self.record_quantity.append(quantity)
        return len(self.records) - 1


class CompiledModel:
    """The one ODE of a circuit. Parameters by qualified or circuit name; results by name."""

    def __init__(self, spec, layout: Layout, source, key: str | None = None):
        """source: the generated module's text, or a function that makes it (compiler.generate);
        key: the text that names it for the caches (default: the source itself)."""
        self.spec, self.layout = spec, layout
        self._source, self._key = source, key
        self._modules = {}
        self._load_s = 0.0   # time spent compiling or loading modules, not yet reported

    def take_load_time(self) -> float:
        """Seconds spent compiling or loading from the cache since the last call [s]."""
        t, self._load_s = self._load_s, 0.0
        return t

    def _timed(self, load):
        import time
        t0 = time.perf_counter()
        mod = load()
        self._load_s += time.perf_counter() - t0
        return mod

    @property
    def source(self) -> str:
        """The generated module's text (made on first use: a cached simulation library needs only
        its name, source_key)."""
        if callable(self._source):
            self._source = self._source()
        return self._source

    @property
    def source_key(self) -> str:
        return self._key if self._key is not None else self.source

    @property
    def n_states(self) -> int:
        return len(self.layout.states)

    def module(self, compiled: bool = True):
        """The generated module: numba-compiled (cached on disk) or the plain-Python twin."""
        key = bool(compiled) and codegen.HAVE_NUMBA
        if key not in self._modules:
            self._modules[key] = self._timed(lambda: codegen.load(self.source, compiled=key))
        return self._modules[key]

    def integrator(self, compiled: bool = True):
        """What integrates: the circuit's C library where a C compiler is (csolver.py, the same
        numbers without numba's per-circuit compile), else module(compiled)."""
        if compiled and "c" not in self._modules:
            from ..compile import csolver
            self._modules["c"] = self._timed(lambda: csolver.load(lambda: self.source, self.n_states,
                                                                  len(self.layout.records), key=self.source_key))
        return (compiled and self._modules["c"]) or self.module(compiled)

    def theta(self, values: dict[str, float] | None = None, base=None) -> np.ndarray:
        """theta with circuit parameters (`psi`) or qualified names (`cbv.pilot_ratio`) set, in SI."""
        th = np.array(self.layout.theta0 if base is None else base, dtype=float)
        for name, v in (values or {}).items():
            for q in self.layout.targets(name):
                k = self.layout.param_index[q]
                if v != self.layout.theta0[k] and getattr(self.layout.params.get(q), "structural", False):
                    raise HydroError(f"{name} = {v:g}: {self.spec.fixed_at_compile(name)}")
                th[k] = v
            if name not in self.layout.bindings and name not in self.layout.param_index \
                    and name not in self.spec.parameters:   # a declared parameter no component uses: no-op
                raise KeyError(f"no parameter '{name}'")
        return th

    def value(self, th, qualified: str) -> float:
        return float(th[self.layout.param_index[qualified]])

    def component_value(self, th, comp: str):
        return lambda name: self.value(th, f"{comp}.{name}")


def signal_quantity(model, ref: str) -> str:
    """The quantity of a state or record of a compiled model by name ("any" if it is neither)."""
    lay = model.layout
    if ref in lay.state_index:
        return lay.state_quantity[lay.state_index[ref]]
    if ref in lay.records:
        return lay.record_quantity[lay.records.index(ref)]
    return "any"


# the quantities the declared outputs are drawn by, one figure each (results/plots.py names the files)
OUTPUT_GROUPS = ("pressure", "length", "velocity", "flow", "force", "angle", "openings")


def outputs_of(model, quantity: str | None = None) -> dict[str, list[str]]:
    """The declared outputs grouped by quantity (one group asked for, or all)."""
    groups: dict[str, list[str]] = {}
    for name, sig in model.spec.outputs.items():
        q = signal_quantity(model, sig.ref)
        q = q if q in OUTPUT_GROUPS else "openings" if q == "dimensionless" else "other"
        if quantity is None or q == quantity:
            groups.setdefault(q, []).append(name)
    return groups


def output_label(model, name: str) -> str:
    """'p2 — piston_side': the output's name and what it measures (its net, or component.quantity)."""
    sig = model.spec.outputs.get(name)
    if sig is None:
        return name
    where = sig.ref[:-2] if sig.ref.endswith(".p") else sig.ref
    return f"{name} — {where}" if where != name else name
