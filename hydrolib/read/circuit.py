"""The circuit file: YAML → a checked `CircuitSpec` (components with SI values, nets, signals).

Every error names file:line:col and the key path; all errors are collected before stopping.
"""
from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from .. import components  # noqa: F401  (fills the registry)
from ..component import REGISTRY, RETIRED, Component, Param, hook
from ..errors import HydroError, HydroWarning
from ..rules import did_you_mean, si_at  # noqa: F401  (both are read from here too)
from ..units import QUANTITIES, _dims, base_si, describe_dims, quantity_of_text, same_quantity, text_dims, to_si
from .yamlsrc import Source, load, loads


# The read stage's hooks on a component (component.hook), each optional:
#   table_key      the file's key that holds its tables ("points")
#   read_tables(reader, body, path)   its tables from that key (default: its one table as [x, y] points)
#   datasheet      {Cv name: (Q key, Δp key)}: a parameter the file may give as a datasheet point (eq. 6)
#   validate()     [(parameter, message)] for values each in range but impossible together
#   port_rules()   {port: (needed, why)}: optional ports this instance's choices need connected
#                  (True) or leave unused, a connection then being ignored (False)
#   in_components  False: declared in a section of its own (the fluid), never under components:
TABLE_KEY = "points"


def table_key_of(cls) -> str:
    return hook(cls, "table_key", TABLE_KEY)


def datasheet_of(cls) -> dict[str, tuple[str, str]]:
    return hook(cls, "datasheet", {})


def in_components(cls) -> bool:
    return hook(cls, "in_components", True)


def validate(comp) -> list[tuple[str, str]]:
    return hook(comp, "validate", list)()


def read_tables(comp, reader, body, path) -> None:
    """A component's one table as a list of [x, y] points with units; `reader` is the loader
    (err, points, points_quantity)."""
    t = comp.tables[0]
    pts = reader.points(body, path, t.x_quantity, None if t.y_quantity == "any" else t.y_quantity, t.size)
    if pts:
        comp.table_values[t.name] = pts
        quantity = reader.points_quantity(body, path)
        if quantity:
            comp.table_quantities[t.name] = quantity


def follows(comp, param: str) -> str:
    """The parameter whose value `param` takes: itself if the file gave it or it has a number as
    default, else the parameter its default names (a valve's return edge, its metering Cv)."""
    p = next((q for q in comp.params if q.name == param), None)
    while p is not None and isinstance(p.default, str) and p.name not in comp.given:
        param = p.default
        p = next((q for q in comp.params if q.name == param), None)
    return param

# names reach file names, CSV headers and generated code: identifiers only, and not too long
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,63}")


def is_name(x) -> bool:
    return isinstance(x, str) and NAME.fullmatch(x) is not None
SECTIONS = ("name", "description", "fluid", "parameters", "components", "connections", "inputs",
            "outputs", "initial", "metrics", "sizing", "optimize", "calibration", "robustness", "ratings", "solver",
            "phases", "format")


class CircuitErrors(HydroError):
    """Several user errors at once, one per line."""

    def __init__(self, errors: list[HydroError]):
        self.errors = errors
        super().__init__("\n".join(str(e) for e in errors))

    def __str__(self) -> str:
        return "\n".join(str(e) for e in self.errors)


@dataclass
class CircuitParameter:
    name: str
    value: float
    quantity: str
    doc: str = ""


@dataclass
class Signal:
    """A declared input or output: a name the data columns use, what it refers to, its unit."""
    name: str
    ref: str
    unit: str
    derivative_of: str = ""   # inputs only: computed as d/dt of this data column (a velocity from s)


@dataclass
class CircuitSpec:
    name: str
    source: Source
    fluid: Component
    components: dict[str, Component]
    nets: dict[str, list[tuple[str, str]]]          # net name -> [(component, port)]
    parameters: dict[str, CircuitParameter]
    bindings: dict[tuple[str, str], str]            # (component, param) -> circuit parameter
    inputs: dict[str, Signal]
    outputs: dict[str, Signal]
    sections: dict[str, Any] = field(default_factory=dict)
    path: Path | None = None
    solver: dict = field(default_factory=dict)   # the `solver:` section in SI (read/solver_section.py)
    phases: dict = field(default_factory=dict)   # `phases: {NAME: [start, end]}` of the duty cycle [s]

    def fixed_at_compile(self, name: str) -> str:
        """Why a value for `name` (a circuit parameter or component.param) cannot arrive after the
        circuit is compiled ("" if it can): it sets a parameter the compiler reads (a structural one)."""
        if name in self.parameters:
            quals = [(c, p) for (c, p), cp in self.bindings.items() if cp == name]
        else:
            comp, _, param = name.partition(".")
            quals = [(comp, param)]
        for comp, param in quals:
            c = self.fluid if comp == "fluid" else self.components.get(comp)
            p = next((q for q in c.all_params() if q.name == param), None) if c is not None else None
            if p is not None and p.structural:
                via = f" (through {comp}.{param})" if name in self.parameters else ""
                return (f"'{name}'{via} fixes the circuit's structure when it compiles ({p.doc.split(' (')[0]}); a value "
                        f"after that would be ignored: give it in the file or with --set, which recompile")
        return ""


def load_circuit(path: str | Path, overrides: dict[str, str] | None = None) -> CircuitSpec:
    src = load(path)
    spec = build(src, overrides or {})
    spec.path = Path(path)
    return spec


def loads_circuit(text: str, filename: str = "<string>", overrides: dict[str, str] | None = None) -> CircuitSpec:
    return build(loads(text, filename), overrides or {})


def build(src: Source, overrides: dict[str, str]) -> CircuitSpec:
    b = _Builder(src)
    spec = b.build(overrides)
    if b.errors:
        raise CircuitErrors(b.errors)
    return spec


class _Builder:
    def __init__(self, src: Source):
        self.src, self.errors, self.broken = src, [], set()
        self.bad_choice = set()   # components with a misspelt choice: rules that read it would cascade
        self.bad_params = set()   # circuit parameters whose value is reported: a $name of one is not
        self.misported = set()    # components with a misspelt port reference

    def err(self, path, message):
        self.errors.append(self.src.error(tuple(path), message))

    def section(self, key, kind=dict):
        data = self.src.data
        value = data.get(key, kind()) if isinstance(data, dict) else kind()
        if value is None:
            value = kind()
        if not isinstance(value, kind):
            self.err((key,), f"expected a {'mapping' if kind is dict else 'list'}")
            return kind()
        return value

    def build(self, overrides) -> CircuitSpec:
        data = self.src.data
        if not isinstance(data, dict):
            raise self.src.error((), "a circuit file is a mapping with 'components' and 'connections'")
        for key in data:
            if key not in SECTIONS:
                self.err((key,), f"unknown section '{key}'{did_you_mean(key, SECTIONS)}")
        self.format(data.get("format"))
        params = self.parameters({k: v for k, v in overrides.items() if "." not in k})
        self.bindings: dict[tuple[str, str], str] = {}
        fluid = self.component("fluid", {"type": "fluid", **self.section("fluid")}, params, ("fluid",))
        comps = {}
        for name, body in self.section("components").items():
            if not is_name(name) or name == "fluid":
                self.err(("components", name), "a component name is a plain identifier (letters, digits, _), not 'fluid'")
                continue
            if not isinstance(body, dict):
                self.err(("components", name), "expected a mapping with 'type' and parameters")
                continue
            comp = self.component(name, body, params, ("components", name))
            if comp is not None:
                comps[name] = comp
            else:
                self.broken.add(name)   # its error is reported; its ports must not cascade into more
        self.component_sets({k: v for k, v in overrides.items() if "." in k}, {"fluid": fluid, **comps})
        nets = self.connections(comps)
        if not self.errors:   # with a broken component, its parameters look unused: no cascade
            self.unused(params)
        inputs = self.signals("inputs", "net")
        outputs = self.signals("outputs", "signal")
        sections = {k: data[k] for k in ("initial", "metrics", "sizing", "optimize", "calibration", "robustness", "ratings") if k in data}
        for key, value in sections.items():   # each is a mapping of its own keys (an empty key read as None)
            if not isinstance(value, dict):
                self.err((key,), "must be a mapping of names to values, got "
                                 f"{'nothing' if value is None else type(value).__name__}")
        name = data.get("name", "circuit")
        if not is_name(name):
            self.err(("name",), "the circuit name is a plain identifier of at most 64 letters, digits and _")
            name = "circuit"
        if not comps and not self.errors:
            self.err(("components",) if "components" in data else (), "a circuit needs components and connections")
        from .solver_section import read_phases, read_solver
        solver, phases = read_solver(self, data.get("solver")), read_phases(self, data.get("phases"), is_name)
        return CircuitSpec(name, self.src, fluid, comps, nets, params, self.bindings, inputs, outputs, sections,
                           solver=solver, phases=phases)

    def format(self, value) -> None:
        """`format: N`, the circuit format the file is written in (read/migrate.py): a newer one is
        refused, never read as if it were this one."""
        from .migrate import FORMAT
        if value is None:
            return
        if not isinstance(value, int) or isinstance(value, bool) or value < 1:
            self.err(("format",), f"format is the whole number of the circuit format the file is written in, got {value!r}")
        elif value > FORMAT:
            self.err(("format",), f"written for circuit format {value}; this hydro reads format {FORMAT} and older "
                                  "(install a newer hydro)")
        elif value < FORMAT:
            self.err(("format",), f"written for circuit format {value}: `hydro migrate FILE` rewrites it into format {FORMAT}")

    # --- circuit parameters -------------------------------------------------------------------
    def parameters(self, overrides) -> dict[str, CircuitParameter]:
        out = {}
        for name, body in self.section("parameters").items():
            path = ("parameters", name)
            if not is_name(name):
                self.err(path, f"a parameter name is a plain identifier, got {name!r}")
                continue
            doc = ""
            if isinstance(body, dict):
                doc = str(body.get("doc", ""))
                body = body.get("value")
            q = self.quantity_of(body, path)
            if q is None:
                self.bad_params.add(name)
                continue
            out[name] = CircuitParameter(name, self.si(body, q, path), q, doc)
        for name, text in overrides.items():
            if name not in out:
                raise HydroError(f"--set {name}: no circuit parameter '{name}'{did_you_mean(name, out)}; "
                                 f"declared: {', '.join(out) or 'none'}", self.src.filename)
            out[name].value = _set_value(name, text, out[name].quantity, self.src.filename)
        return out

    def component_sets(self, overrides, comps) -> None:
        """--set component.param=VALUE (or component.effect.param): the value replaces the file's,
        and a binding to a circuit parameter, for this run."""
        for name, text in overrides.items():
            comp_name, _, param = name.partition(".")
            comp = comps.get(comp_name)
            if comp is None:
                raise HydroError(f"--set {name}: no component '{comp_name}'{did_you_mean(comp_name, comps)}",
                                 self.src.filename)
            declared = {p.name: p for p in comp.all_params()}
            if param not in declared:
                raise HydroError(f"--set {name}: '{comp.type}' has no parameter '{param}'"
                                 f"{did_you_mean(param, declared)}", self.src.filename)
            p = declared[param]
            x = _set_value(name, text, p.quantity, self.src.filename)
            if not p.lo <= x <= p.hi:
                raise HydroError(f"--set {name}={text}: {x:g} is outside [{p.lo:g}, {p.hi:g}] (SI)", self.src.filename)
            comp.values[param] = x
            self.bindings.pop((comp_name, param), None)
            for key, message in validate(comp):
                if key == param:
                    raise HydroError(f"--set {name}={text}: {message}", self.src.filename)

    def unused(self, params) -> None:
        """A declared parameter no component uses changes nothing: say so (a typo in a $name?)."""
        import warnings
        used = set(self.bindings.values())
        for name in params:
            if name not in used:
                warnings.warn(HydroWarning(f"circuit parameter '{name}' is declared but no component uses it",
                                           self.src.where(("parameters", name))))

    def quantity_of(self, value, path) -> str | None:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return "dimensionless"
        if isinstance(value, str):
            try:
                dims = text_dims(value)
            except Exception:
                self.err(path, f"cannot read '{value}' as a quantity")
                return None
            known = quantity_of_text(value)
            if known is not None:
                return known
            desc = describe_dims(dims)
            if dims == "":
                return "dimensionless"
            if any(desc == f"a {name.replace('_', ' ')}" for name in QUANTITIES):
                self.err(path, f"'{value}': {desc} with an angle in its unit that no quantity has "
                               "(a displacement is per revolution: cm^3/rev; a speed in rpm or rad/s)")
                return None
            self.err(path, f"'{value}' is {desc}, not a quantity hydro knows")
            return None
        self.err(path, "expected a number or a value with a unit")
        return None

    def si(self, value, quantity, path) -> float:
        try:
            return to_si(value, quantity)
        except ValueError as exc:
            self.err(path, str(exc))
            return float("nan")

    # --- components ---------------------------------------------------------------------------
    def component(self, name, body, params, path) -> Component | None:
        type_ = body.get("type")
        cls = REGISTRY.get(type_) if isinstance(type_, str) else None
        if isinstance(type_, str) and type_ in RETIRED:
            self.err(path + ("type",), RETIRED[type_])
            return None
        if cls is None:
            self.err(path + ("type",), f"unknown component type '{type_}'"
                     f"{did_you_mean(type_, [t for t, c in REGISTRY.items() if in_components(c)])}")
            return None
        comp = cls(name=name, given=set(body))
        declared = {p.name: p for p in cls.params}
        datasheet = datasheet_of(cls)
        ds_keys = {k for pair in datasheet.values() for k in pair}
        tables = {t.name: t for t in cls.tables}
        table_key = table_key_of(cls)
        known = set(declared) | ds_keys | {"type", "effects", "doc"} | ({table_key} if tables else set()) | set(cls.choices)
        comp.choice = {k: options[0] for k, options in cls.choices.items()}
        for key, value in body.items():
            kpath = path + (key,)
            if key in cls.choices:
                if value not in cls.choices[key]:
                    self.err(kpath, f"'{cls.type}' has no {key} {value!r}{did_you_mean(value, cls.choices[key])}; "
                             f"choose from {', '.join(cls.choices[key])}")
                    self.bad_choice.add(name)
                else:
                    comp.choice[key] = value
            elif key not in known:
                self.err(kpath, f"'{cls.type}' has no parameter '{key}'{did_you_mean(key, known - {'type'})}")
            elif key in declared:
                comp.values[key] = self.value(value, declared[key], params, kpath, name)
            elif key in ds_keys:
                q = "flow" if key in ("nominal_flow", "rated_flow") else "pressure"
                comp.values[key] = self.si(self.resolve(value, params, kpath), q, kpath)
        for cv_name, (q_key, dp_key) in datasheet.items():
            q = comp.values.pop(q_key, None)
            dp = comp.values.get(dp_key, declared[dp_key].default) if dp_key in declared else comp.values.pop(dp_key, None)
            if q is not None and cv_name in body:
                self.err(path + (q_key,), f"give either '{cv_name}' or '{q_key}' with '{dp_key}', not both")
            elif q is not None and dp is None:
                self.err(path + (q_key,), f"'{q_key}' needs '{dp_key}' too (eq. 6)")
            elif q is not None and not dp > 0:   # eq. 6 divides by its root
                self.err(path + (dp_key if dp_key in body else q_key,),
                         f"'{dp_key}' must be above 0 (eq. 6: Cv = Q_nom / sqrt(Δp_nom)), got {dp:g} Pa")
                comp.values[cv_name] = float("nan")   # reported: not 'missing' as well
            elif q is not None:
                comp.values[cv_name] = q / dp ** 0.5  # eq. 6: Cv = Q_nom / sqrt(dp_nom)
                lo, hi = declared[cv_name].lo, declared[cv_name].hi
                if not lo <= comp.values[cv_name] <= hi:   # said where the user wrote it, not as the Cv
                    self.err(path + (q_key,), f"'{q_key}' {q * 6e4:g} l/min gives {cv_name} = "
                             f"{comp.values[cv_name]:g} (eq. 6: Cv = Q/√Δp), outside [{lo:g}, {hi:g}] (SI)"
                             + ("; a flow through the valve is above 0" if q <= 0 else ""))
        misspelt = {k for k in body if k not in known}
        for p in cls.params:
            if p.name not in comp.values and isinstance(p.default, str):   # as another parameter
                comp.values[p.name] = comp.values[follows(comp, p.name)]
            elif p.name not in comp.values:
                # a misspelling of it is already reported: one mistake, one error line
                if p.default is None and not difflib.get_close_matches(p.name, misspelt, n=1, cutoff=0.6):
                    self.err(path, f"missing parameter '{p.name}' ({p.doc})")
                comp.values[p.name] = p.default if p.default is not None else float("nan")
        if tables:
            hook(comp, "read_tables", lambda *a: read_tables(comp, *a))(self, body.get(table_key), path + (table_key,))
        self.effects(comp, body.get("effects"), params, path + ("effects",))
        for key, message in ([] if name in self.bad_choice else validate(comp)):
            self.err(path + (key,), message)
        return comp

    def resolve(self, value, params, path):
        if isinstance(value, str) and value.startswith("$"):
            ref = value[1:]
            if ref in self.bad_params:
                return None
            if ref not in params:
                self.err(path, f"no circuit parameter '{ref}'{did_you_mean(ref, params)}")
                return None
            return params[ref]
        return value

    def value(self, value, param: Param, params, path, comp_name) -> float:
        if value is None:
            self.err(path, f"'{param.name}' has no value; give one ({param.doc})")
            return float("nan")
        v = self.resolve(value, params, path)
        if v is None:
            return float("nan")
        if isinstance(v, CircuitParameter):
            if not same_dimension(v.quantity, param.quantity):
                self.err(path, f"circuit parameter '{v.name}' is a {v.quantity.replace('_', ' ')}, "
                         f"'{param.name}' needs a {param.quantity.replace('_', ' ')}")
                return float("nan")
            self.bindings[(comp_name, param.name)] = v.name
            x = v.value
        else:
            x = self.si(v, param.quantity, path)
        if x == x and not (param.lo <= x <= param.hi):
            self.err(path, f"{x:g} is outside the range of '{param.name}' [{param.lo:g}, {param.hi:g}] (SI)")
        return x

    def effects(self, comp, body, params, path):
        for eff in comp.effects:
            for p in eff.params:
                comp.values.setdefault(f"{eff.name}.{p.name}", p.default)
        if body is None:
            return
        if isinstance(body, list):
            body = {str(k): {} for k in body}
        if not isinstance(body, dict):
            self.err(path, "expected a list of effect names or a mapping effect -> parameters")
            return
        known = {e.name: e for e in comp.effects}
        for name, values in body.items():
            if name not in known:
                self.err(path + (name,), f"'{comp.type}' has no effect '{name}'{did_you_mean(name, known)}"
                         f"; effects: {', '.join(known) or 'none'}")
                continue
            comp.effects_on.add(name)
            # qualified as the layout knows them (effect.param), so a $binding lands on the right slot
            eff_params = {p.name: replace(p, name=f"{name}.{p.name}") for p in known[name].params}
            for key, v in (values or {}).items():
                if key not in eff_params:
                    self.err(path + (name, key), f"effect '{name}' has no parameter '{key}'{did_you_mean(key, eff_params)}")
                    continue
                comp.values[f"{name}.{key}"] = self.value(v, eff_params[key], params, path + (name, key), comp.name)

    def points_quantity(self, body, path) -> str:
        """The quantity of a table's y values written with units ('' if all are bare SI numbers);
        points in two quantities (bar and mm) are an error."""
        found = {}
        for i, (_, y) in enumerate(body):
            q = quantity_of_text(y) if isinstance(y, str) and not _is_number(y) else None
            if q is not None:
                found.setdefault(q, i)
        if len(found) > 1:
            (qa, _), (qb, ib) = list(found.items())[:2]
            self.err(path + (ib,), f"the points mix a {qa.replace('_', ' ')} and a {qb.replace('_', ' ')}")
        return next(iter(found), "")

    def points(self, body, path, xq, yq, limit=16):
        if not isinstance(body, list) or len(body) < 1 or len(body) > limit:
            self.err(path, f"expected a list of 1 to {limit} [x, y] points")
            return None
        xs, ys = [], []
        for i, pt in enumerate(body):
            if not (isinstance(pt, list) and len(pt) == 2):
                self.err(path + (i,), "expected a point [x, y]")
                return None
            try:
                xs.append(to_si(pt[0], xq))
                ys.append(to_si(pt[1], yq) if yq else _base_si(pt[1]))
            except ValueError as exc:
                self.err(path + (i,), str(exc))
                return None
        if any(b <= a for a, b in zip(xs, xs[1:])):
            self.err(path, "the x values of the points must increase strictly")
            return None
        return xs, ys

    # --- nets and signals ---------------------------------------------------------------------
    def connections(self, comps) -> dict[str, list[tuple[str, str]]]:
        nets, seen = {}, {}
        for net, ports in self.section("connections").items():
            path = ("connections", net)
            if not is_name(net):
                self.err(path, "a net name is a plain identifier")
                continue
            if not isinstance(ports, list):
                self.err(path, "expected a list of ports 'component.port'")
                continue
            nets[net] = []
            for i, ref in enumerate(ports):
                cp = self.port_ref(ref, comps, path + (i,))
                if cp is None:
                    continue
                if cp in seen:
                    self.err(path + (i,), f"port '{ref}' is already in net '{seen[cp]}'; a port belongs to one net")
                    continue
                seen[cp] = net
                nets[net].append(cp)
        for name, comp in comps.items():
            for port in comp.ports:
                if not port.optional and (name, port.name) not in seen and name not in self.misported:
                    self.err(("components", name), f"port '{name}.{port.name}' ({port.doc}) is in no net")
            for port, (needed, why) in ({} if name in self.bad_choice else hook(comp, "port_rules", dict)()).items():
                if needed and (name, port) not in seen:
                    self.err(("components", name), f"port '{name}.{port}' is in no net, and {why}")
                elif not needed and (name, port) in seen:
                    self.err(("connections", seen[(name, port)]), f"port '{name}.{port}' is connected, but {why}")
        return nets

    def port_ref(self, ref, comps, path):
        if not isinstance(ref, str) or "." not in ref:
            self.err(path, f"expected 'component.port', got {ref!r}")
            return None
        comp, port = ref.split(".", 1)
        if comp in self.broken:
            return None
        if comp not in comps:
            self.err(path, f"no component '{comp}'{did_you_mean(comp, comps)}")
            return None
        if comps[comp].port(port) is None:
            self.misported.add(comp)   # its ports' 'in no net' would be this same mistake again
            names = [p.name for p in comps[comp].ports]
            self.err(path, f"'{comps[comp].type}' has no port '{port}'{did_you_mean(port, names)}; ports: {', '.join(names)}")
            return None
        return comp, port

    def signals(self, key, ref_key) -> dict[str, Signal]:
        out = {}
        for name, body in self.section(key).items():
            path = (key, name)
            if not is_name(name):   # it becomes a CSV column header and a file's legend
                self.err(path, f"an {key[:-1]} name is a plain identifier (letters, digits, _), got {name!r}")
                continue
            if name == "time" or (key == "outputs" and name in (self.src.data.get("inputs") or {})):
                self.err(path, f"'{name}' is already a column of the results ("
                               f"{'the time' if name == 'time' else 'an input'}); name the {key[:-1]} otherwise")
                continue
            if isinstance(body, str):
                body = {ref_key: body}
            allowed = {ref_key, "unit", "doc"} | ({"derivative_of"} if key == "inputs" else set())
            if not isinstance(body, dict) or ref_key not in body or set(body) - allowed:
                self.err(path, f"expected {{{ref_key}: ..., unit: ...}}")
                continue
            out[name] = Signal(name, str(body[ref_key]), str(body.get("unit", "")), str(body.get("derivative_of", "")))
        return out


def same_dimension(a: str, b: str) -> bool:
    if "any" in (a, b):   # a signal block's gain or limit takes whatever it is given
        return True
    return same_quantity(a, b)


def _set_value(name, text, quantity, filename) -> float:
    """A --set value: with a unit, or a bare number in SI; finite, or an error."""
    try:
        x = to_si(_number_or_text(text), quantity, allow_bare=True)
    except ValueError as exc:
        raise HydroError(f"--set {name}={text}: {exc}", filename) from None
    if not math.isfinite(x):
        raise HydroError(f"--set {name}={text}: not a finite number", filename)
    return x


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _number_or_text(text: str):
    try:
        return float(text)
    except ValueError:
        return text


def _base_si(value) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, str):
        try:
            return base_si(value)
        except Exception:
            pass
    raise ValueError(f"cannot read {value!r} as a value with a unit")
