"""What a component declares: ports, parameters, states, effects — and the registry by YAML type.

A component is declarations plus `emit`, which writes its kernel calls into the one generated
right-hand side through the compiler's `Emitter` (it never sees an index).

Kernels are plain float functions that run as Python and under numba from the same text. Two rules
keep both fast and bit-identical: take tables as (vector, offset, size), never as slices (a slice
is a new reference-counted array per call); write x * x, never x ** 2 (CPython computes ** with
libm's pow, which can be one ulp off the product that numba computes).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, ClassVar

from . import kernel_subset

HYDRAULIC, MECHANICAL, SIGNAL, ROTARY = "hydraulic", "mechanical", "signal", "rotary"
MOTION_DOMAINS = (MECHANICAL, ROTARY)   # a net owned by what moves: (s, v, F) or (angle, speed, torque)


@dataclass(frozen=True)
class Port:
    name: str
    domain: str
    doc: str = ""
    # signal: "in" or "out"; mechanical: "motion" (owns s, v) or "force"; hydraulic: "" or "pressure"
    role: str = ""
    optional: bool = False
    # a signal input's quantity: a source of another quantity (a profile in bar) is refused on it
    quantity: str = ""


@dataclass(frozen=True)
class Param:
    name: str
    quantity: str
    default: float | str | None   # None: required; a name: that parameter's value (until given)
    doc: str
    lo: float = float("-inf")
    hi: float = float("inf")
    group: str = "dynamics"
    fit: bool = True      # calibration may fit it (False: a chosen value that data cannot tell)
    # read when the circuit compiles (a segment count): it fixes the structure, so a value that
    # arrives after compiling (a tolerance, a variable, an FMU parameter) is refused, never ignored
    structural: bool = False


@dataclass(frozen=True)
class Table:
    """A piecewise-linear function with `size` points, stored in theta as xs then ys."""
    name: str
    size: int
    x_quantity: str
    y_quantity: str
    doc: str


@dataclass(frozen=True)
class State:
    name: str
    quantity: str
    doc: str
    atol: float   # absolute tolerance [SI]
    typical: float  # magnitude for finite-difference steps [SI]


@dataclass(frozen=True)
class Effect:
    """Switchable physics of a component: off by default, with its own parameters; `reveal` says
    which experiment shows it apart from effects that look alike on other data."""
    name: str
    doc: str
    params: tuple[Param, ...] = ()
    reveal: str = ""
    candidate: bool = True   # False: an operating condition the user declares, never a calibration guess
    sparse: bool = False     # a dictionary of shapes, fitted as a sparse sum when the catalogue runs out


@dataclass
class Component:
    """One instance in a circuit: its name and its values (SI), as the loader checked them."""

    type: ClassVar[str] = ""
    doc: ClassVar[str] = ""
    ports: ClassVar[tuple[Port, ...]] = ()
    params: ClassVar[tuple[Param, ...]] = ()
    tables: ClassVar[tuple[Table, ...]] = ()
    states: ClassVar[tuple[State, ...]] = ()
    effects: ClassVar[tuple[Effect, ...]] = ()
    kernels: ClassVar[tuple[Callable, ...]] = ()  # functions whose source goes into the rhs
    # named options written as words in the file (a valve's centre): key -> allowed, first = default
    choices: ClassVar[dict[str, tuple[str, ...]]] = {}

    name: str = ""
    values: dict[str, float] = field(default_factory=dict)
    table_values: dict[str, tuple[list[float], list[float]]] = field(default_factory=dict)
    table_quantities: dict[str, str] = field(default_factory=dict)   # a table's y values, if they had units
    effects_on: set[str] = field(default_factory=set)
    given: set[str] = field(default_factory=set)     # the keys the circuit file wrote for it
    choice: dict[str, str] = field(default_factory=dict)   # the options chosen (see `choices`)

    def emit(self, e) -> None:  # pragma: no cover - every component overrides
        raise NotImplementedError

    def emit_dynamics(self, e) -> None:
        """Derivatives that need every force on a mechanical net (mechanisms only)."""

    @classmethod
    def port(cls, name: str) -> Port | None:
        return next((p for p in cls.ports if p.name == name), None)

    @classmethod
    def all_params(cls) -> list[Param]:
        """Own parameters, then every effect's, named `effect.param`, then the effect switches."""
        out = list(cls.params)
        for eff in cls.effects:
            out += [Param(f"{eff.name}.{p.name}", p.quantity, p.default, p.doc, p.lo, p.hi, "effect", p.fit,
                          p.structural) for p in eff.params]
        return out


def hook(comp, name: str, default=None):
    """An optional hook a stage reads from a component: the component's own, else the stage's
    default. The class holds the modelling protocol (ports, parameters, tables, states, effects,
    kernels, choices, emit); every other hook is declared, with its default and its meaning, in
    the stage that reads it, so a new part implements only what it needs:
      read      table_key, read_tables, datasheet, validate, port_rules, in_components,
                follows (read/circuit.py)
      compile   signal_quantity, dynamics_inputs (compile/compiler.py)
      solve     initial, velocity_state (solve/simulate.py)
      analyses  sizing_rules (analyses/sizing.py), check (analyses/validity.py), energy_role,
                energy_input (analyses/energy.py), classical_law, classical_law_doc,
                bench_estimates, term_scale, term_curve, implausible (analyses/calibrate/)
      results   symbol, schematic_source (results/schematic*.py), figure_signals
                (results/plots.py), initial_kernels (results/fmu.py), assumptions (the report)"""
    return getattr(comp, name, default)


class Run:
    """A run as a component's hooks read it (check, term_curve, implausible): a signal by name
    (`run["cylinder.velocity"]`, SI), the times (`run.t`) and the pressure at one of its ports
    (`run.pressure(comp, "piston")`); nothing of the solver. The stage that calls a hook makes it
    from its own results (`Run.of(solution)`), so a part depends on this interface alone."""

    __slots__ = ("_nets", "_read", "t")

    def __init__(self, t, read, nets: dict):
        self.t, self._read, self._nets = t, read, nets

    @classmethod
    def of(cls, sol) -> "Run":
        """The view of a solution (anything with t, [name] and its circuit's nets)."""
        return sol if isinstance(sol, Run) else cls(sol.t, sol.__getitem__, sol.model.spec.nets)

    def __getitem__(self, name: str):
        return self._read(name)

    def pressure(self, comp, port: str):
        """The pressure [Pa] over the run at one of comp's hydraulic ports (its net's)."""
        net = next(n for n, ports in self._nets.items() if (comp.name, port) in ports)
        return self._read(f"{net}.p")


def port_pressure(comp, run, port: str):
    """The pressure [Pa] over a run at one of a component's hydraulic ports (Run.pressure)."""
    return Run.of(run).pressure(comp, port)


REGISTRY: dict[str, type[Component]] = {}
# types a circuit file may still name, with what to write now (a file written for a retired type
# is refused with that sentence, never read with another convention)
RETIRED: dict[str, str] = {}


def register(cls: type[Component]) -> type[Component]:
    if cls.type in REGISTRY:
        raise RuntimeError(f"component type {cls.type!r} registered twice")
    for kernel in cls.kernels:          # the kernels' language, kept by every backend (kernel_subset.py)
        kernel_subset.check(kernel)
    REGISTRY[cls.type] = cls
    return cls


def retire(type_: str, instead: str) -> None:
    """A type that is no longer read: `instead` says, in one sentence, how to write it now."""
    RETIRED[type_] = instead


def state(name, quantity, doc) -> State:
    """A State with tolerances from its quantity (what 'accurate' means for it)."""
    atol, typical = _TOL.get(quantity, (1e-8, 1.0))
    return State(name, quantity, doc, atol, typical)


_TOL = {
    "pressure": (10.0, 1e6),             # 1e-4 bar
    "angle": (1e-8, 1.0),
    "angular_velocity": (1e-8, 0.1),
    "shaft_speed": (1e-6, 10.0),
    "length": (1e-8, 0.1),
    "velocity": (1e-8, 0.1),
    "dimensionless": (1e-8, 1.0),
    "spool_velocity": (1e-7, 10.0),
    "integral": (1e-10, 0.01),
}
