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
    # (recorded signal, legend label, figure group) offered to `hydro simulate`'s figures
    figure_signals: ClassVar[tuple[tuple[str, str, str], ...]] = ()
    # signal inputs read only in emit_dynamics (not by the outputs): they impose no emit order
    dynamics_inputs: ClassVar[tuple[str, ...]] = ()
    # what the model of this component leaves out, in a sentence each, for the report
    assumptions: ClassVar[tuple[str, ...]] = ()
    # a parameter the file may give as a datasheet point instead (eq. 6): Cv name -> (Q key, Δp key)
    datasheet: ClassVar[dict[str, tuple[str, str]]] = {}
    # the file's key that holds this component's tables (read by read_tables)
    table_key: ClassVar[str] = "points"
    # a mechanism's velocity state (initial: hold finds the pressures that keep it at rest); "" if none
    velocity_state: ClassVar[str] = ""
    # the schematic lays the circuit out from its sources of pressure or flow (a supply, a pump)
    schematic_source: ClassVar[bool] = False
    # False: declared in a section of its own (the fluid), never under components:
    in_components: ClassVar[bool] = True
    # what the energy audit counts it as (analyses/energy.py): loss (burns what it draws: a valve,
    # an orifice, friction), source, load (work on a mechanism), storage, boundary (a tank)
    energy_role: ClassVar[str] = "loss"
    # a source with a drive of its own: the record of that drive's power [W] (its own losses are
    # that input less what it delivers); "" where it has none
    energy_input: ClassVar[str] = ""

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

    def symbol(self, pen) -> None:
        """This component's ISO 1219-1 symbol, drawn with the schematic's Pen (see schematic.py);
        by default a block with the type's name."""
        pen.block(self.type.replace("_", "\n"))

    def read_tables(self, reader, body, path) -> None:
        """This component's tables from the file's `table_key` value. By default its one table as a
        list of [x, y] points with units; `reader` is the loader (err, points, points_quantity)."""
        t = self.tables[0]
        pts = reader.points(body, path, t.x_quantity, None if t.y_quantity == "any" else t.y_quantity, t.size)
        if pts:
            self.table_values[t.name] = pts
            quantity = reader.points_quantity(body, path)
            if quantity:
                self.table_quantities[t.name] = quantity

    def validate(self) -> list[tuple[str, str]]:
        """(parameter, message) for values that are each in range but impossible together."""
        return []

    def port_rules(self) -> dict[str, tuple[bool, str]]:
        """Optional ports that this instance's choices need connected (True) or leave unused, so
        that a connection would be ignored (False): port -> (needed, why)."""
        return {}

    def sizing_rules(self) -> list:
        """This component's design rules of section 4: callables rule(ctx) on a sizing.Sizing."""
        return []

    def check(self, sol) -> list[str]:
        """Warnings where this component's results leave its validity (sentences)."""
        return []

    def signal_quantity(self, port: str) -> str:
        """The quantity of the value at one of this component's signal ports ('' if any, or not known)."""
        declared = self.port(port)
        return declared.quantity if declared is not None else ""

    # the law an engineer fits by hand (calibrate/reference.py prints its fit beside the selection's):
    # the names of its parameters, and the law in words
    classical_law = ()          # a class attribute (not a dataclass field)
    classical_law_doc = ""

    def bench_estimates(self, model, experiments) -> dict[str, dict]:
        """Estimates of this component's parameters by a closed formula on bench data, beside the
        model-based fit: name -> {value, unit, samples, doc}; {} where it has none or the data
        are not its bench (the CBV's eq. 14-16)."""
        return {}

    def port_pressure(self, sol, port: str):
        """The pressure [Pa] over a run at one of this component's hydraulic ports (its net's)."""
        net = next(n for n, ports in sol.model.spec.nets.items() if (self.name, port) in ports)
        return sol[f"{net}.p"]

    def term_scale(self, effect: str) -> float:
        """The size [SI] of a sparse effect's coefficients on this component (sets their range and
        the step that measures each shape's effect)."""
        return 1.0

    def term_curve(self, effect: str, value, sol):
        """A sparse effect's fitted sum for its figure: (x record, x values, y values, x label,
        y label, y record); x and y records are this component's, the y record a measured output
        may be compared with (then x and y are in SI, as the records; with None for both records
        the values may be in the display units their labels name). y may be a dict of labelled
        values over the same x (one sum per part, a valve's edges). None where the component has
        no figure for it."""
        return None

    def implausible(self, effect: str, value, sol) -> str:
        """Why a fitted effect is not physical on this run ("" if it is); value(name) reads the
        effect's fitted parameter. Calibration refuses such a fit, as it refuses one at a bound."""
        return ""

    def initial(self, value) -> dict[str, float]:
        """Initial values of the internal states, given `value(name)` of this component's params."""
        return {s.name: 0.0 for s in self.states}

    def initial_kernels(self) -> dict[str, float | str | tuple]:
        """initial() as code that runs where Python does not (the FMU, from the host's parameters):
        per state a number (a constant), a parameter's name (its value), or (kernel, parameter
        names) for kernel(*values). The default reads initial() itself: a state it sets to a
        parameter's value is that parameter, a number a constant. A component whose initial()
        computes (the boom's angle from its stroke) declares its own, with a kernel C can be made of."""
        try:
            start = self.initial(_Named)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"{self.type}.initial() computes: declare initial_kernels()") from exc
        out = {}
        for k, v in start.items():
            if not isinstance(v, (_Named, int, float)):
                raise TypeError(f"{self.type}.initial() computes '{k}': declare initial_kernels()")
            out[k] = v.name if isinstance(v, _Named) else float(v)
        return out

    def follows(self, param: str) -> str:
        """The parameter whose value `param` takes: itself if the file gave it or it has a number as
        default, else the parameter its default names (a valve's return edge, its metering Cv)."""
        p = next((q for q in self.params if q.name == param), None)
        while p is not None and isinstance(p.default, str) and p.name not in self.given:
            param = p.default
            p = next((q for q in self.params if q.name == param), None)
        return param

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


class _Named:
    """A parameter's name where initial_kernels() reads initial(): `_Named("initial_stroke")`
    is what initial() returns for a state it starts at that parameter's value; arithmetic on it
    fails, which says that initial() computes."""

    def __init__(self, name: str):
        self.name = name
