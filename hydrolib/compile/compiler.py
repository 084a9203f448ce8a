"""The netlist compiler: checks the structure, lays out states and theta, emits one rhs.

Every hydraulic net without a fixed pressure gets one pressure state,
dp/dt = β_eff(p)/ΣV · ΣQ (eq. 7, 10-11). Components only see names; this module owns every index.
"""
from __future__ import annotations

import ast
import inspect
import os
import textwrap
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..read.circuit import CircuitSpec, follows
from ..component import HYDRAULIC, MECHANICAL, MOTION_DOMAINS, ROTARY, SIGNAL, Component, hook
from ..errors import HydroError
from ..smooth_laws import clip01, follow_band, metered_flow, pwl, sat, signed_sqrt, table_bracket, table_lerp
from .model import CompiledModel, Layout
from .error_weights import error_weights_source
from ..expr import Expr
from .names import annotate, index_names
from .powers import power_records
from .sparsity import jacobian_pattern, lu_kernels, structure_source

SHARED_KERNELS = (signed_sqrt, metered_flow, clip01, sat, pwl, table_bracket, table_lerp, follow_band)


def compile_circuit(spec: CircuitSpec, emit: frozenset[str] = frozenset()) -> CompiledModel:
    """The circuit's one ODE. `emit` ("component.effect") are effects whose code is generated
    although the file does not switch them on (the calibration's sparse terms): the theta layout
    is the same either way, so the two models' thetas are interchangeable."""
    from . import SYNTAX
    with SYNTAX:
        return _compile(spec, emit)


def _compile(spec: CircuitSpec, emit: frozenset[str]) -> CompiledModel:
    nets = check_structure(spec)
    layout = lay_out(spec, nets)
    e = Emitter(spec, nets, layout, emit=frozenset(emit))
    for comp in order(spec, nets):
        e.begin(comp)
        comp.emit(e)
    for comp in spec.components.values():
        e.begin(comp, "dynamics")
        comp.emit_dynamics(e)
    e.begin(None)
    e.finish_nets()
    power_records(e)
    check_signals(spec, layout)
    source, key = generate(spec, e)
    return CompiledModel(spec, layout, source, key)


def _flat_pattern(a: np.ndarray) -> str:
    """A boolean array as one expression of its true entries' flat indices."""
    idx = np.flatnonzero(a).tolist()
    return f"np.isin(np.arange({a.size}), np.array({idx}, dtype=np.int64)).reshape({', '.join(map(str, a.shape))})"


def check_signals(spec: CircuitSpec, layout: Layout) -> None:
    """Each output names a signal that exists, and each declared unit fits its quantity."""
    from ..read.circuit import CircuitErrors, did_you_mean
    from ..units import si_factor
    from ..units import QUANTITIES, _dims, angle_rule
    errors = []
    for key, signals in (("outputs", spec.outputs), ("inputs", spec.inputs)):
        for sig in signals.values():
            ref = sig.ref
            if key == "outputs" and ref not in layout.state_index and ref not in layout.records:
                head = ref.partition(".")[0]
                own = [n for n in [*layout.states, *layout.records] if n.partition(".")[0] == head]
                have = f"; {head}'s signals: {', '.join(n.partition('.')[2] for n in own)}" if own else ""
                errors.append(spec.source.error((key, sig.name, "signal"), f"no signal '{ref}'"
                              f"{did_you_mean(ref, [*layout.states, *layout.records])} (a net's .p, a "
                              f"mechanical net's .s/.v/.F, or component.quantity){have}"))
                continue
            if sig.unit in ("", "-"):
                continue
            if key == "inputs":   # its quantity is the data's: the unit must at least convert by a factor
                try:
                    si_factor(sig.unit)
                except ValueError as exc:
                    why = str(exc) if str(exc) != sig.unit else "not a unit hydro can convert by a factor"
                    errors.append(spec.source.error((key, sig.name, "unit"), f"'{sig.unit}': {why}"))
                continue
            q = layout.record_quantity[layout.records.index(ref)] if ref in layout.records else \
                layout.state_quantity[layout.state_index[ref]]
            if q == "any":
                continue
            try:
                si_factor(sig.unit)
                ok = _dims(sig.unit) == _dims(QUANTITIES[q][0] or "dimensionless")
                if ok:
                    angle_rule(sig.unit, f"1 {sig.unit}", q, hertz=False)
            except ValueError as exc:   # the angle rule: Hz or a bare volume where a revolution belongs
                errors.append(spec.source.error((key, sig.name, "unit"), str(exc).replace("'1 ", "'")))
                continue
            except Exception:  # noqa: BLE001 - pint's own errors for a unit it cannot read
                ok = False
            if not ok:
                errors.append(spec.source.error((key, sig.name, "unit"), f"'{sig.unit}' is not a unit of "
                              f"{q.replace('_', ' ')} (e.g. {QUANTITIES[q][2].split()[-1]})"))
    if errors:
        raise CircuitErrors(errors)


@dataclass
class Net:
    name: str
    domain: str
    ports: list[tuple[str, str]]
    owner: str | None = None         # component that sets its pressure / motion / value
    input: str | None = None         # circuit input that may drive it (signal nets)


def check_structure(spec: CircuitSpec) -> dict[str, Net]:
    errors, nets = [], {}
    for name, ports in spec.nets.items():
        where = spec.source.where(("connections", name))
        domains = {spec.components[c].port(p).domain for c, p in ports}
        if len(domains) > 1:
            errors.append(HydroError(f"net '{name}' mixes {' and '.join(sorted(domains))} ports", where))
            continue
        if not ports:
            errors.append(HydroError(f"net '{name}' has no ports", where))
            continue
        domain = domains.pop()
        owners = [c for c, p in ports if spec.components[c].port(p).role in ("pressure", "motion", "out")]
        if len(owners) > 1:
            what = {HYDRAULIC: "fix its pressure", MECHANICAL: "own its motion", ROTARY: "own its rotation",
                    SIGNAL: "drive it"}[domain]
            errors.append(HydroError(f"net '{name}': {', '.join(owners)} all {what}; only one may", where))
            continue
        nets[name] = Net(name, domain, ports, owners[0] if owners else None)
        if domain in MOTION_DOMAINS and not owners:
            what = "a boom, a mass" if domain == MECHANICAL else "a rotary inertia"
            errors.append(HydroError(f"{domain} net '{name}' has nothing that moves ({what})", where))
    for sig in spec.inputs.values():
        net = nets.get(sig.ref)
        if net is None or net.domain != SIGNAL:
            errors.append(HydroError(f"input '{sig.name}' must name a signal net; '{sig.ref}' is not one",
                                     spec.source.where(("inputs", sig.name))))
        else:
            net.input = sig.name
    for net in nets.values():
        if net.domain == SIGNAL and net.owner is None and net.input is None:
            errors.append(HydroError(f"signal net '{net.name}' has no driver", spec.source.where(("connections", net.name))))
        elif net.domain == SIGNAL:
            errors += signal_quantity_errors(spec, net)
    if errors:
        from ..read.circuit import CircuitErrors
        raise CircuitErrors(errors)
    return nets


# The compile stage's hooks on a component (component.hook), each optional:
#   signal_quantity(port)  the quantity of the value at one of its signal ports ('' if any, or not
#                          known); by default the port's declared quantity
#   dynamics_inputs        signal inputs read only in emit_dynamics (not by the outputs): they
#                          impose no emit order
def signal_quantity(comp, port: str) -> str:
    own = hook(comp, "signal_quantity")
    if own is not None:
        return own(port)
    declared = comp.port(port)
    return declared.quantity if declared is not None else ""


def signal_quantity_errors(spec: CircuitSpec, net: Net) -> list[HydroError]:
    """A signal's source and the inputs it drives measure one quantity (a profile in bar on a
    valve's command is refused); a source or an input that does not say what it gives passes."""
    from ..units import _name, quantity_of_text, same_quantity
    if net.owner is not None:
        port = next(p for c, p in net.ports if c == net.owner and spec.components[c].port(p).role == "out")
        given, who = signal_quantity(spec.components[net.owner], port), f"'{net.owner}.{port}'"
    else:
        unit = spec.inputs[net.input].unit
        try:
            given = quantity_of_text(f"1 {unit}") if unit not in ("", "-") else ""
        except Exception:  # noqa: BLE001 - an unreadable unit is reported where the data is read
            given = ""
        who = f"input '{net.input}' (in {unit})"
    out = []
    for c, p in net.ports:
        wanted = spec.components[c].port(p).quantity
        if given and wanted and not same_quantity(given, wanted):
            out.append(HydroError(f"net '{net.name}': {who} gives a {_name(given)}, but '{c}.{p}' takes a "
                                  f"{_name(wanted)} ({spec.components[c].port(p).doc})",
                                  spec.source.where(("connections", net.name))))
    return out


def lay_out(spec: CircuitSpec, nets: dict[str, Net]) -> Layout:
    lay = Layout()
    for net in nets.values():
        if net.domain == HYDRAULIC and net.owner is None:
            lay.add_state(f"{net.name}.p", "pressure", spec.solver.get("atol", {}).get("pressure", 10.0), 1e6)
    for comp in [spec.fluid, *spec.components.values()]:
        for st in comp.states:
            atol = spec.solver.get("atol", {}).get(st.quantity, st.atol)   # the circuit's solver: section
            lay.add_state(f"{comp.name}.{st.name}", st.quantity, atol, st.typical)
        for p in comp.all_params():
            lay.add_param(f"{comp.name}.{p.name}", comp.values[p.name], p)
        for eff in comp.effects:
            lay.add_switch(f"{comp.name}.{eff.name}.on", eff.name in comp.effects_on)
        for t in comp.tables:
            xs, ys = comp.table_values.get(t.name, ([0.0], [0.0]))
            lay.add_table(f"{comp.name}.{t.name}", t.size, xs, ys)
    for (comp, param), cparam in spec.bindings.items():
        lay.bind(cparam, f"{comp}.{param}")
    for name in spec.inputs:
        lay.add_input(name)
    return lay


def order(spec: CircuitSpec, nets: dict[str, Net]) -> list[Component]:
    """Components sorted so that whoever sets a net's pressure, motion or value comes first."""
    after: dict[str, set[str]] = {c: set() for c in spec.components}
    for net in nets.values():
        if net.owner:
            for c, p in net.ports:
                # a port read only by the dynamics (an integrator's input) needs no order: its
                # derivative is emitted after every component has set its outputs
                if p in hook(spec.components[c], "dynamics_inputs", ()):
                    continue
                if c != net.owner:
                    after[c].add(net.owner)
                elif spec.components[c].port(p).role == "in":   # its output feeds its own input
                    raise HydroError(f"algebraic loop: '{c}.{p}' is driven by '{c}' itself (net '{net.name}'); "
                                     "a signal depends on itself", spec.source.where(("connections", net.name)))
    done, out = set(), []
    while len(out) < len(after):
        ready = [c for c in after if c not in done and after[c] <= done]
        if not ready:
            loop = sorted(c for c in after if c not in done)
            raise HydroError(f"algebraic loop through {', '.join(loop)}: a signal depends on itself",
                             spec.source.where(("connections",)))
        for c in ready:
            done.add(c)
            out.append(spec.components[c])
    return out


@dataclass
class Emitter:
    """What components write into: code lines, and per net its flows, volumes and forces."""
    spec: CircuitSpec
    nets: dict[str, Net]
    layout: Layout
    comp: Component | None = None
    lines: list[str] = field(default_factory=list)
    flows: dict[str, list[str]] = field(default_factory=dict)
    volumes: dict[str, list[str]] = field(default_factory=dict)
    forces: dict[str, list[str]] = field(default_factory=dict)
    kernels: list = field(default_factory=list)
    counter: int = 0
    emit: frozenset = frozenset()
    # (component, port) -> what it delivers into the net there [W]: p·q of its flows, v·F of its
    # forces (the energy audit's records, analyses/energy.py)
    delivered: dict = field(default_factory=dict)

    def __post_init__(self):
        self.port_net = {cp: n for n in self.nets.values() for cp in n.ports}
        self.ids = {name: name for name in self.nets}   # variables named by their net: p_piston_side
        if self.layout.inputs:   # where t falls in the data table, once for every input
            self.lines.append("tab_lo, tab_w = table_bracket(t, tab)")
        self.lines.append("# net pressures (states)")
        for name in self.nets:
            if f"{name}.p" in self.layout.state_index:
                self.lines.append(f"p_{self.ids[name]} = y[{self.layout.state_index[name + '.p']}]")
        self.names = {}
        # what the fluid computes once per call, before any component (its factors at the oil's
        # temperature): fluid parameter -> the factor that scales it
        self.fluid_factors = self.spec.fluid.emit_prelude(self)

    def fluid_th(self, param) -> Expr:
        """A fluid parameter's theta read as the file gives it (not at the oil's temperature)."""
        return Expr.item("th", self.layout.param_index[f"fluid.{param}"])

    def use(self, fn) -> None:
        """A kernel the generated code calls by name in a line written as text."""
        if fn not in self.kernels:
            self.kernels.append(fn)

    def begin(self, comp, what: str = "") -> None:
        """A comment line per component, so that the generated code reads by name."""
        self.comp = comp
        if comp is None:
            self.lines.append("# nets: flows into volumes (eq. 7, 10-11), motions, records")
        else:
            self.lines.append(f"# {comp.name} ({comp.type}){' ' + what if what else ''}")

    def _net(self, port) -> Net | None:
        return self.port_net.get((self.comp.name, port))

    def net_of(self, port) -> str:
        return self._net(port).name

    def th(self, param) -> Expr:
        """A parameter's theta read; one that follows another (Param.default a name) reads that one,
        so a fit or an optimisation of the other moves both."""
        return Expr.item("th", self.layout.param_index[f"{self.comp.name}.{follows(self.comp, param)}"])

    def on(self, effect) -> Expr:
        """An effect's switch, 1.0 on and 0.0 off: a term multiplied by it is gated (sparsity.py
        keeps what it reads apart, so a dormant effect costs the Jacobian nothing)."""
        return Expr.item("th", self.layout.param_index[f"{self.comp.name}.{effect}.on"])

    def gated(self, effect, term) -> Expr:
        """term while the effect is on, 0 while it is off: on × term."""
        return self.on(effect) * term

    def index(self, param) -> Expr:
        """A parameter's theta index, for a kernel that reads several in a row from th."""
        return Expr(ast.Constant(self.layout.param_index[f"{self.comp.name}.{param}"]))

    def emits(self, effect) -> bool:
        """Whether an effect that costs time when off generates code: switched on in the file, or asked for."""
        return effect in self.comp.effects_on or f"{self.comp.name}.{effect}" in self.emit

    def table(self, name) -> tuple[str, str, str]:
        """A table as the kernel arguments (vector, offset, size): see smooth_laws.pwl."""
        a, n = self.layout.tables[f"{self.comp.name}.{name}"]
        return "th", str(a), str(n)

    def fluid(self, param) -> Expr:
        """A fluid parameter (bulk_modulus, density, ...) as a theta read, at the oil's temperature."""
        factor = self.fluid_factors.get(param)
        return self.fluid_th(param) * Expr.name(factor) if factor else self.fluid_th(param)

    def dp_t(self) -> Expr:
        return self.fluid("laminar_pressure_drop")

    def state(self, name) -> Expr:
        return Expr.item("y", self.layout.state_index[f"{self.comp.name}.{name}"])

    def deriv(self, name, expr) -> None:
        self.lines.append(f"dy[{self.layout.state_index[f'{self.comp.name}.{name}']}] = {expr}")

    def _name(self, hint) -> str:
        """A local variable named by its component and what it holds (cbv__cbv_flow_0)."""
        base = f"{self.comp.name}__{hint}" if self.comp is not None else f"net__{hint}"
        k = self.names.get(base, 0)
        self.names[base] = k + 1
        return base if k == 0 else f"{base}{k + 1}"

    def assign(self, names: tuple[str, ...], expr) -> None:
        """names = expr (a kernel's tuple, named by the caller)."""
        self.lines.append(f"{', '.join(names)} = {expr}")

    def local(self, hint, expr) -> Expr:
        var = self._name(hint)
        self.lines.append(f"{var} = {expr}")
        return Expr.name(var)

    def call(self, fn, *args, n=1):
        """outs = fn(args): a kernel's value(s) as locals (one, or a list of n)."""
        if fn not in self.kernels:
            self.kernels.append(fn)
        base = self._name(fn.__name__)
        outs = [base] if n == 1 else [f"{base}_{i}" for i in range(n)]
        self.lines.append(f"{', '.join(outs)} = {fn.__name__}({', '.join(map(str, args))})")
        return Expr.name(outs[0]) if n == 1 else [Expr.name(o) for o in outs]

    def p(self, port) -> Expr:
        return Expr.name(f"p_{self.ids[self._net(port).name]}")

    def inflow(self, port) -> Expr:
        """Everything the components emitted so far flows into the net at port, as one sum."""
        return Expr.text(" + ".join(self.flows.get(self._net(port).name, ["0.0"])))

    def set_pressure(self, port, expr) -> None:
        self.lines.append(f"{self.p(port)} = {expr}")

    def flow(self, port, expr) -> None:
        net = self._net(port)
        self.flows.setdefault(net.name, []).append(f"({expr})")
        self.delivered.setdefault((self.comp.name, port), []).append(f"{self.p(port)} * ({expr})")

    def volume(self, port, expr) -> None:
        self.volumes.setdefault(self._net(port).name, []).append(str(expr))

    def connected(self, port) -> bool:
        return self._net(port) is not None

    def sig_in(self, port) -> Expr | None:
        net = self._net(port)
        return Expr.name(f"sig_{self.ids[net.name]}") if net else None

    def sig_out(self, port, expr) -> None:
        net = self._net(port)
        if net is None:
            return
        self.lines.append(f"sig_{self.ids[net.name]} = {self._maybe_input(net, expr)}")

    def _maybe_input(self, net: Net, expr) -> str:
        if net.input is None:
            return str(expr)
        row, flag = self.layout.inputs[net.input]
        return f"table_lerp(tab, {row}, tab_lo, tab_w) if th[{flag}] > 0.5 else {expr}"

    def motion(self, port) -> tuple[Expr, Expr]:
        i = self.ids[self._net(port).name]
        return Expr.name(f"s_{i}"), Expr.name(f"v_{i}")

    def set_motion(self, port, s, v) -> None:
        ms, mv = self.motion(port)
        self.lines += [f"{ms} = {s}", f"{mv} = {v}"]

    def force(self, port, expr) -> None:
        net = self._net(port)
        self.forces.setdefault(net.name, []).append(str(expr))
        self.delivered.setdefault((self.comp.name, port), []).append(f"{self.motion(port)[1]} * ({expr})")

    def total_force(self, port) -> Expr:
        return Expr.text(" + ".join(self.forces.get(self._net(port).name, ["0.0"])))

    def record(self, name, expr, quantity) -> None:
        k = self.layout.add_record(f"{self.comp.name}.{name}", quantity)
        self.lines.append(f"rec[{k}] = {expr}")

    def beta(self, p) -> Expr:
        """β_eff at pressure p (eq. 7 with the fluid's effects), as the fluid writes it."""
        return self.spec.fluid.bulk_modulus_at(self, p)

    def finish_nets(self) -> None:
        lay = self.layout
        for net in self.nets.values():
            i = self.ids[net.name]
            if net.domain == HYDRAULIC:
                self.lines.append(f"rec[{lay.add_record(net.name + '.p', 'pressure')}] = p_{i}")
                if net.owner is not None:   # a held pressure: what flows out of the source into it
                    flows = " + ".join(self.flows.get(net.name, ["0.0"]))
                    self.lines.append(f"rec[{lay.add_record(net.name + '.q', 'flow')}] = -({flows})")
                if net.owner is None:
                    vols = self.volumes.get(net.name)
                    if not vols:
                        raise HydroError(f"net '{net.name}' has no volume: add a volume component or a "
                                         "cylinder chamber to it", self.spec.source.where(("connections", net.name)))
                    flows = " + ".join(self.flows.get(net.name, ["0.0"]))
                    k = lay.state_index[f"{net.name}.p"]
                    self.lines.append(f"dy[{k}] = {self.beta(f'p_{i}')} / "
                                      f"({' + '.join(vols)}) * ({flows})")
            elif net.domain in MOTION_DOMAINS:
                names = (("s", "length"), ("v", "velocity"), ("F", "force")) if net.domain == MECHANICAL else \
                    (("angle", "angle"), ("speed", "shaft_speed"), ("torque", "torque"))
                for (q, qty), var in zip(names, (f"s_{i}", f"v_{i}")):
                    self.lines.append(f"rec[{lay.add_record(f'{net.name}.{q}', qty)}] = {var}")
                self.lines.append(f"rec[{lay.add_record(f'{net.name}.{names[2][0]}', names[2][1])}] = "
                                  f"{' + '.join(self.forces.get(net.name, ['0.0']))}")
            else:
                if net.owner is None:   # driven by data only
                    # first, but after the table bracket that it reads
                    self.lines.insert(1 if self.layout.inputs else 0, f"sig_{i} = {self._maybe_input(net, '0.0')}")
                self.lines.append(f"rec[{lay.add_record(net.name, 'any')}] = sig_{i}")


def _drop_empty_headings(lines: list[str]) -> list[str]:
    """A component's comment line only where code follows it (a volume only adds to a sum)."""
    out = []
    for i, line in enumerate(lines):
        nxt = lines[i + 1] if i + 1 < len(lines) else "#"
        if line.startswith("# ") and nxt.startswith("# "):
            continue
        out.append(line)
    return out


def unique_kernels(fns) -> list:
    """Each kernel once; two different functions with one name are an error, never a silent merge."""
    out: dict[str, object] = {}
    for fn in fns:
        other = out.get(fn.__name__)
        if other is not None and other is not fn:
            raise RuntimeError(f"two kernels named '{fn.__name__}': {other.__module__}.{other.__qualname__} and "
                               f"{fn.__module__}.{fn.__qualname__}; rename one")
        out[fn.__name__] = fn
    return list(out.values())


# HYDRO_JACOBIAN=differences keeps the integrator's column-coloured differences (the check on the
# exact Jacobian, and the bench's baseline); by default the Jacobian is generated (forward.py)
JACOBIAN_ENV = "HYDRO_JACOBIAN"
JACOBIAN_STUB = """@jit
def jac_exact(t, y: np.ndarray, th: np.ndarray, tab: np.ndarray, jac: np.ndarray, ft: np.ndarray):
    \"\"\"Not generated: the integrator takes differences (EXACT_JAC = 0).\"\"\"
    return 0.0
"""


def jacobian_part(spec: CircuitSpec, body: list[str], n: int, kernels) -> list[str]:
    """EXACT_JAC and jac_exact: the rhs's Jacobian by forward mode (forward.py), or, where its rules
    do not reach or differences are asked for, a stub, and the integrator takes differences."""
    from .forward import NotDifferentiable, jacobian_source
    if os.environ.get(JACOBIAN_ENV, "").lower() == "differences" or n == 0:
        return ["EXACT_JAC = 0", JACOBIAN_STUB]
    try:
        return ["# the Jacobian, exact: forward mode generated from the rhs (forward.py)", "EXACT_JAC = 1",
                jacobian_source(body, n, kernels)]
    except NotDifferentiable as exc:     # said once, with the reason: slower, never silently
        from .csolver import _say_once
        _say_once(f"{spec.name}: the Jacobian is taken by differences ({exc} has no derivative rule)")
        return ["EXACT_JAC = 0", JACOBIAN_STUB]


def outputs_source(spec: CircuitSpec, layout, lines: list[str]) -> str:
    """`outputs(t, y, th, tab, dy, rec)`: rhs writing only the declared outputs' records, with only
    the lines they need (a backward pass over the straight-line body), and layout.output_records
    set. What a calibration compares is a few records (the crane's s of its 60), yet every sample
    of every fit computed them all: a sixth of a crane calibration's simulations."""
    keep = sorted({layout.records.index(o.ref) for o in spec.outputs.values() if o.ref in layout.records})
    body, needed = [], set()
    for stmt in reversed(ast.parse("\n".join(lines)).body):   # one statement a line, comments dropped
        line = lines[stmt.lineno - 1]
        target = stmt.targets[0] if isinstance(stmt, ast.Assign) and len(stmt.targets) == 1 else None
        if target is None:                              # none so far: kept, whatever it is
            wanted = True
        elif isinstance(target, ast.Subscript):         # rec[k] or dy[k]
            wanted = target.value.id == "rec" and target.slice.value in keep
        else:
            names = [target] if isinstance(target, ast.Name) else target.elts
            wanted = any(n.id in needed for n in names)
        if wanted:
            body.append(line)
            needed |= {n.id for n in ast.walk(stmt) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
    layout.output_records = keep
    text = "\n".join("    " + line for line in reversed(body)) or "    pass"
    return "\n".join(["@jit", "def outputs(t, y, th, tab, dy, rec):",
                      '    """rhs with only the declared outputs\' records, and the lines they need."""', text, ""])


def generate(spec: CircuitSpec, e: Emitter):
    """(the module's source, made when first asked for; the text that names it). The Jacobian's
    code (forward.py) is the costly part to make, 0.22 s of the crane's 0.31 s compile, and a
    function of the rest of the text and forward.py alone: the name stands in for it, so a run
    whose simulation library is cached never makes it."""
    declared = [fn for comp in spec.components.values() for fn in comp.kernels]
    kernels = unique_kernels([*SHARED_KERNELS, *declared, *e.kernels])
    n = len(e.layout.states)
    switches = frozenset(i for name, i in e.layout.param_index.items() if name.endswith(".on"))
    base, gates = jacobian_pattern(e.lines, n, switches)
    parts = [f"N_REC = {max(1, len(e.layout.records))}", "P_ATM = 1e5",
             "# a compile-time constant, so that the integrator's small loops are unrolled",
             f"N_STATES = {n}",
             "# the Jacobian's structure (sparsity.py), for a reader: dy[i] may depend on y[j] (column n: t)",
             f"JAC_BASE = {_flat_pattern(base)}",
             "# as the integrator reads it: flat indices, always and per effect switch (index, on?),",
             "# and the sparse L U's structure",
             structure_source(base, gates), "",
             "# the iteration matrix's L U on that structure, one statement per entry",
             lu_kernels(base, [g[2] for g in gates]), ""]
    for fn in kernels:
        parts += ["@jit", textwrap.dedent(inspect.getsource(fn)), ""]
    raw = _drop_empty_headings(e.lines)
    jac_body = [line for line in raw if not line.startswith("rec[")]
    names = index_names(e.layout)
    lines = [annotate(line, names) for line in raw]
    body = "\n".join("    " + line for line in lines)
    states = "\n".join(f"    y[{i}] {name} [{q}]" for i, (name, q) in
                       enumerate(zip(e.layout.states, e.layout.state_quantity)))
    after = ["@jit", "def rhs(t, y, th, tab, dy, rec):",
             f'    """{spec.name}: {len(e.layout.states)} states, {len(e.layout.theta0)} parameters.\n\n'
             f'    States, in order:\n{states}\n    """',
             body, ""]
    # the integrator's copy: the same lines without the records, which it never reads (20 % faster)
    body = "\n".join("    " + line for line in lines if not line.startswith("rec["))
    after += ["@jit", "def deriv(t, y, th, tab, dy):", '    """rhs without the records."""', body, ""]
    after.append(outputs_source(spec, e.layout, lines))
    after += error_weights_source(spec, e)

    def source() -> str:
        return "\n".join(parts + jacobian_part(spec, jac_body, n, kernels) + after)
    forward = Path(__file__).with_name("forward.py").read_text()
    key = "\n".join(parts + ["# the Jacobian of:", *jac_body, forward, os.environ.get(JACOBIAN_ENV, "")] + after)
    return source, key
