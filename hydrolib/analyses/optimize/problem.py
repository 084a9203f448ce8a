"""The design problem of section 5, as the circuit declares it (`optimize:`).

Variables are circuit parameters (a range, or a discrete set). Each design is simulated at the
operating cases: the maximum and a minimum value of the `load` parameter (or, without one, the
circuit as declared). Per case the error is the concept's objective, a weighted sum of terms on the
declared metrics (eq. 32: O/O_nom; eq. 33: half O/O_nom, half 1 - ξ̄_cbv); a violated constraint
or a failed simulation sets that case's error to `penalty` (1: no better than the initial design).
Eq. 34 averages the cases. A concept may also fix variables and add its own conditions for a
design to count as that concept ("works").
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from ...read.circuit import did_you_mean, si_at
from ...errors import HydroError
from ..metrics import bound_quantity

NON_NEGATIVE = ("peak", "oscillation", "overshoot", "settling_time")
# the section's keys: what they hold (the reference in docs/ is made from this)
SETTINGS = {
    "variables": "NAME: {min, max} or {values: [...]}: circuit parameters the optimiser moves, with units",
    "load": "a circuit parameter: the load of the operating cases (with max_load, min_load, load_step)",
    "max_load": "the heavier operating case (eq. 34)", "min_load": "the lighter one (--search-load-range moves it)",
    "load_step": "the step of the load-range search",
    "objective": "[{metric, weight, normalise: nominal, target}, ...]: e as a weighted sum of metrics (eq. 32-33)",
    "constraints": "METRIC: {min, max}: bounds every design must keep",
    "concepts": "NAME: {doc, objective, fixed, works}: design concepts, each its own objective (the crane's three)",
    "penalty": "number (default 1, the paper's): e of a design that breaks a constraint or fails to simulate",
    "infeasible": "cliff (default: the penalty alone) or graded (the penalty plus how far it is broken)",
    "tolerance": "number (default 1e-3): the Complex stops when best and worst e agree within it",
    "max_evaluations": "whole number (default 120): designs of one optimisation in all",
    "seed": "whole number (default 1)", "restarts": "whole number (default 1): independent complexes",
    "start": "scan (default: from a coarse scan) or random (the paper's random complex)"}
STARTS = ("scan", "random")   # the first complex: from a coarse scan (default), or the paper's random one
# a design that breaks a constraint costs: `cliff`, the penalty alone (the paper's e = 1, a cliff
# the Complex method cannot read a direction from), or `graded`, the penalty plus how far it is
# outside each bound, relative to the bound (feasibility first: every feasible design below the
# penalty is better than any infeasible one, and of two infeasible ones the nearer wins)
INFEASIBLE = ("cliff", "graded")


@dataclass(frozen=True)
class Variable:
    name: str                       # a circuit parameter
    lo: float
    hi: float
    values: tuple[float, ...] | None = None   # a discrete set (evaluated at the nearest value)


@dataclass(frozen=True)
class Term:
    """weight · (m / m_nominal if normalise, |m - target| if target, else m)."""
    metric: str
    weight: float = 1.0
    normalise: bool = False
    target: float | None = None


@dataclass(frozen=True)
class Bound:
    """lo ≤ metric ≤ hi, in SI (scale: SI per reported unit of the metric)."""
    name: str
    metric: str
    lo: float = -math.inf
    hi: float = math.inf
    scale: float = 1.0
    doc: str = ""

    def holds(self, m: dict) -> bool:
        x = m[self.metric] * self.scale
        return self.lo <= x <= self.hi

    def violation(self, m: dict) -> float:
        """How far outside the bound, relative to it (0 inside)."""
        x = m[self.metric] * self.scale
        over = max(self.lo - x, x - self.hi, 0.0)
        edge = self.lo if x < self.lo else self.hi
        return over / max(abs(edge), 1e-300) if over > 0 else 0.0

    def text(self, unit: str) -> str:
        k = 1.0 / self.scale
        parts = ([f"≥ {self.lo * k:g}"] if self.lo > -math.inf else []) + \
                ([f"≤ {self.hi * k:g}"] if self.hi < math.inf else [])
        return f"{self.metric} {' and '.join(parts)} {unit}".strip()


@dataclass(frozen=True)
class Concept:
    name: str
    doc: str
    objective: tuple[Term, ...]
    works: tuple[Bound, ...] = ()       # the concept's own conditions
    fixed: tuple[str, ...] = ()         # variables held at their declared values
    default: bool = False               # run when no --concept is given


@dataclass(frozen=True)
class OptimizeSpec:
    variables: tuple[Variable, ...]
    concepts: dict
    constraints: tuple[Bound, ...] = ()
    load: str | None = None         # the circuit parameter carrying the load (operating case)
    max_load: float | None = None
    min_load: float | None = None
    load_step: float | None = None
    load_unit: tuple[str, float] = ("kg", 1.0)   # display unit of the load, SI per unit
    penalty: float = 1.0
    tolerance: float = 1e-3
    max_evaluations: int = 120
    seed: int = 1
    restarts: int = 1               # independent complexes per optimisation; the paper runs one
    initial: dict = field(default_factory=dict)   # the initial design (circuit values): nominal
    units: dict = field(default_factory=dict)     # metric -> reported unit
    start: str = "scan"             # the first complex: from a coarse scan, or "random" (the paper's)
    infeasible: str = "cliff"       # what a broken constraint costs (INFEASIBLE)

    def with_(self, **kw) -> "OptimizeSpec":
        return replace(self, **{k: v for k, v in kw.items() if v is not None})

    def for_concept(self, concept: str) -> tuple[Variable, ...]:
        fixed = self.concepts[concept].fixed
        return tuple(v for v in self.variables if v.name not in fixed)

    def cases(self, min_load) -> tuple:
        """The operating cases of one design: (max load, min load), or the circuit as declared."""
        return (self.max_load, min_load) if self.load else (None,)

    @property
    def nominal_metrics(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(t.metric for c in self.concepts.values() for t in c.objective if t.normalise))


def read_optimize_spec(spec, metrics: dict | None = None, units: dict | None = None) -> OptimizeSpec:
    """The circuit's `optimize:` section in SI, every error at its file:line:col.

    `metrics` are the circuit's declared metrics (name -> Metric) with `units` their reported units."""
    src, sec = spec.source, spec.sections.get("optimize")
    if not isinstance(sec, dict):
        raise HydroError("no 'optimize:' section; hydro optimize needs design variables, an objective "
                         "and constraints on declared metrics", src.filename)
    metrics = metrics or {}
    units = units or {}
    legacy = {k for k in sec if k.endswith("_limit") and k[:-6] in metrics}   # p3_ss_limit: 180 bar
    unknown = set(sec) - set(SETTINGS) - legacy
    if unknown:
        k = sorted(unknown)[0]
        raise src.error(("optimize", k), f"unknown optimize setting '{k}'{did_you_mean(k, SETTINGS)}; "
                        f"settings: {', '.join(SETTINGS)}")
    variables = _variables(spec, src, sec)
    load, loads, load_unit = _load(spec, src, sec)
    constraints = tuple(_bound(spec, src, ("optimize", "constraints", name), name, body, metrics)
                        for name, body in _mapping(src, sec, "constraints").items())
    constraints += tuple(_bound(spec, src, ("optimize", k), k[:-6], {"max": sec[k]}, metrics) for k in sorted(legacy))
    top = _objective(src, ("optimize", "objective"), sec.get("objective"), metrics)
    concepts = _concepts(spec, src, sec, top, metrics, {v.name for v in variables})
    return OptimizeSpec(
        tuple(variables), concepts, constraints, load, *loads, load_unit,
        _number(src, sec, "penalty", 1.0), _number(src, sec, "tolerance", 1e-3),
        _count(src, sec, "max_evaluations", 120), _count(src, sec, "seed", 1, low=0), _count(src, sec, "restarts", 1),
        {n: p.value for n, p in spec.parameters.items()}, dict(units), _start(src, sec), _infeasible(src, sec))


def _infeasible(src, sec) -> str:
    value = sec.get("infeasible", "cliff")
    if value not in INFEASIBLE:
        raise src.error(("optimize", "infeasible"), f"infeasible is one of {', '.join(INFEASIBLE)} "
                        f"(what a broken constraint costs), got {value!r}{did_you_mean(str(value), INFEASIBLE)}")
    return value


def _start(src, sec) -> str:
    value = sec.get("start", "scan")
    if value not in STARTS:
        raise src.error(("optimize", "start"), f"start is one of {', '.join(STARTS)}, got {value!r}")
    return value


def _mapping(src, sec, key) -> dict:
    body = sec.get(key) or {}
    if not isinstance(body, dict):
        raise src.error(("optimize", key), f"'{key}' is a mapping")
    return body


def _variables(spec, src, sec) -> list[Variable]:
    raw = sec.get("variables")
    if not isinstance(raw, dict) or not raw:
        raise src.error(("optimize",), "missing 'variables' (circuit parameters with a range or a set of values)")
    out = []
    for name, body in raw.items():
        where = ("optimize", "variables", name)
        if name not in spec.parameters:
            raise src.error(where, f"'{name}' is not a circuit parameter{did_you_mean(name, spec.parameters)} "
                            f"(have: {', '.join(spec.parameters) or 'none'})")
        if spec.fixed_at_compile(name):
            raise src.error(where, f"an optimisation variable cannot be it: {spec.fixed_at_compile(name)}")
        q = spec.parameters[name].quantity
        if isinstance(body, dict) and "values" in body:
            if not isinstance(body["values"], list) or not body["values"]:
                raise src.error(where + ("values",), "expected a non-empty list of values")
            vals = tuple(sorted(si_at(src, where + ("values", i), v, q) for i, v in enumerate(body["values"])))
            out.append(Variable(name, vals[0], vals[-1], vals))
        elif isinstance(body, dict) and {"min", "max"} <= set(body):
            lo, hi = si_at(src, where + ("min",), body["min"], q), si_at(src, where + ("max",), body["max"], q)
            if not lo < hi:
                raise src.error(where, f"min must be below max for '{name}'")
            out.append(Variable(name, lo, hi))
        else:
            raise src.error(where, f"variable '{name}' needs {{values: [...]}} or {{min: ..., max: ...}}")
        _within_range(spec, src, where, out[-1])
    return out


def _within_range(spec, src, where, var: Variable) -> None:
    """Every value a variable may take is legal for each component parameter bound to it."""
    for (comp, param), cparam in spec.bindings.items():
        if cparam != var.name:
            continue
        c = spec.fluid if comp == "fluid" else spec.components[comp]
        p = next(q for q in c.all_params() if q.name == param)
        if var.lo < p.lo or var.hi > p.hi:
            raise src.error(where, f"'{var.name}' spans [{var.lo:g}, {var.hi:g}] (SI), outside the range of "
                            f"{comp}.{param} [{p.lo:g}, {p.hi:g}]")


def _load(spec, src, sec):
    """(parameter, (max, min, step), display unit) of the operating cases; all None without a load."""
    from ...units import display_unit
    load = sec.get("load")
    if load is None:
        for key in ("max_load", "min_load", "load_step"):
            if key in sec:
                raise src.error(("optimize", key), f"'{key}' needs 'load:' (the parameter that carries the load)")
        return None, (None, None, None), ("", 1.0)
    if load not in spec.parameters:
        raise src.error(("optimize", "load"), f"'{load}' is not a circuit parameter{did_you_mean(load, spec.parameters)}")
    q = spec.parameters[load].quantity
    value = spec.parameters[load].value
    get = lambda key, d: si_at(src, ("optimize", key), sec[key], q) if key in sec else d  # noqa: E731
    mx, mn = get("max_load", value), get("min_load", None)
    step = get("load_step", None)
    if mn is None:
        raise src.error(("optimize", "load"), "a load needs 'min_load' too (the second operating case)")
    if not 0 < mn < mx:
        raise src.error(("optimize", "min_load"), "min_load must lie between 0 and max_load")
    if step is not None and not step > 0:
        raise src.error(("optimize", "load_step"), "load_step must be positive")
    unit, k = display_unit(q)
    return load, (mx, mn, step), (unit, 1.0 / k)


def _bound(spec, src, path, name, body, metrics) -> Bound:
    """{metric?, min?, max?, doc?}: the metric is `name` unless given; values in the metric's unit."""
    if not isinstance(body, dict) or not ({"min", "max"} & set(body)) or set(body) - {"metric", "min", "max", "doc"}:
        raise src.error(path, "expected {min: ..., max: ...} (either or both), optionally metric: NAME")
    metric = body.get("metric", name)
    if metric not in metrics:
        raise src.error(path, f"no metric '{metric}'{did_you_mean(metric, metrics)} (declared: "
                        f"{', '.join(metrics) or 'none'}; add it under metrics:)")
    q, scale = bound_quantity(metrics[metric])
    lo = si_at(src, path + ("min",), body["min"], q) if "min" in body else -math.inf
    hi = si_at(src, path + ("max",), body["max"], q) if "max" in body else math.inf
    if not lo <= hi:
        raise src.error(path, "min must not exceed max")
    if metrics[metric].kind in NON_NEGATIVE and hi < 0:
        raise src.error(path + ("max",), f"'{metric}' ({metrics[metric].kind}) is never negative: "
                        "no design could meet this bound")
    return Bound(name, metric, lo, hi, scale, str(body.get("doc", "")))


def _objective(src, path, body, metrics) -> tuple[Term, ...] | None:
    if body is None:
        return None
    body = [body] if isinstance(body, (str, dict)) else body
    if not isinstance(body, list) or not body:
        raise src.error(path, "expected a list of terms {metric, weight?, normalise?: nominal, target?}")
    terms = []
    for i, t in enumerate(body):
        t = {"metric": t} if isinstance(t, str) else t
        where = path + (i,)
        if not isinstance(t, dict) or "metric" not in t or set(t) - {"metric", "weight", "normalise", "target"}:
            raise src.error(where, "expected {metric: NAME, weight: w, normalise: nominal, target: x}")
        if t["metric"] not in metrics:
            raise src.error(where + ("metric",), f"no metric '{t['metric']}'{did_you_mean(t['metric'], metrics)} "
                            f"(declared: {', '.join(metrics) or 'none'})")
        if t.get("normalise", "nominal") != "nominal":
            raise src.error(where + ("normalise",), "normalise takes 'nominal' (the initial design's value)")
        weight, target = t.get("weight", 1.0), t.get("target")
        if not _finite(weight) or (target is not None and not _finite(target)):
            raise src.error(where, "weight and target are finite numbers")
        terms.append(Term(t["metric"], float(weight), "normalise" in t, None if target is None else float(target)))
    return tuple(terms)


def _concepts(spec, src, sec, top, metrics, variables) -> dict[str, Concept]:
    raw = _mapping(src, sec, "concepts")
    if not raw:
        if top is None:
            raise src.error(("optimize",), "missing 'objective' (terms on declared metrics)")
        return {"design": Concept("design", "the declared objective", top)}
    out = {}
    for name, body in raw.items():
        path = ("optimize", "concepts", name)
        body = body or {}
        if not isinstance(body, dict) or set(body) - {"doc", "objective", "works", "fixed", "default"}:
            raise src.error(path, "a concept is {doc, objective?, works?, fixed?, default?}")
        obj = _objective(src, path + ("objective",), body.get("objective"), metrics) or top
        if obj is None:
            raise src.error(path, "no objective: give one here or under optimize.objective")
        fixed = body.get("fixed", [])
        if not isinstance(fixed, list) or set(fixed) - variables:
            raise src.error(path + ("fixed",), f"fixed lists design variables ({', '.join(sorted(variables))})")
        works = tuple(_bound(spec, src, path + ("works", k), k, b, metrics) for k, b in (body.get("works") or {}).items())
        out[name] = Concept(name, str(body.get("doc", "")), obj, works, tuple(fixed), body.get("default") is True)
    return out


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _number(src, sec, key, default) -> float:
    v = sec.get(key, default)
    if not _finite(v) or v <= 0:
        raise src.error(("optimize", key), f"'{key}' must be a positive number, got {v!r}")
    return float(v)


def _count(src, sec, key, default, low=1) -> int:
    v = sec.get(key, default)
    if not isinstance(v, int) or isinstance(v, bool) or v < low:
        raise src.error(("optimize", key), f"'{key}' must be a whole number ≥ {low}, got {v!r}")
    return v


def override_variables(spec, ospec: OptimizeSpec, options: list[str] | None) -> OptimizeSpec:
    """--variable NAME=LO:HI (continuous) or NAME=V1,V2,... (a discrete set), units optional."""
    from ...units import to_si
    if not options:
        return ospec
    variables = {v.name: v for v in ospec.variables}
    for text in options:
        name, _, rng = (x.strip() for x in text.partition("="))
        if name not in spec.parameters or not rng:
            raise HydroError(f"--variable {text}: expected NAME=LO:HI or NAME=V1,V2,... with NAME a circuit "
                             f"parameter ({', '.join(spec.parameters)})")
        if spec.fixed_at_compile(name):
            raise HydroError(f"--variable {text}: an optimisation variable cannot be it: {spec.fixed_at_compile(name)}")
        q = spec.parameters[name].quantity
        try:
            if ":" in rng:
                lo, hi = (to_si(x.strip(), q, allow_bare=True) for x in rng.split(":"))
                if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                    raise ValueError("LO must be below HI, both finite")
                variables[name] = Variable(name, lo, hi)
            else:
                vals = tuple(sorted(to_si(x.strip(), q, allow_bare=True) for x in rng.split(",") if x.strip()))
                if not vals or not all(math.isfinite(v) for v in vals):
                    raise ValueError("expected one or more finite values")
                variables[name] = Variable(name, vals[0], vals[-1], vals)
        except ValueError as exc:
            raise HydroError(f"--variable {text}: {exc}") from None
    return replace(ospec, variables=tuple(variables.values()))


def feasible(m: dict | None, ospec: OptimizeSpec) -> bool:
    """The declared constraints at one case (a failed simulation is infeasible)."""
    return m is not None and all(b.holds(m) for b in ospec.constraints)


def term_value(t: Term, m: dict, nominal: dict) -> float:
    x = m[t.metric]
    if t.normalise:
        x = x / nominal[t.metric]
    if t.target is not None:
        x = abs(x - t.target)
    return t.weight * x


def load_error(concept: str, m: dict | None, nominal: dict, ospec: OptimizeSpec) -> float:
    """e at one case: the concept's objective (eq. 32, 33); the penalty if a constraint fails."""
    if not feasible(m, ospec):
        if m is None or ospec.infeasible == "cliff":   # a failed simulation: no distance to read
            return ospec.penalty
        return ospec.penalty + sum(b.violation(m) for b in ospec.constraints)
    terms = ospec.concepts[concept].objective
    e = term_value(terms[0], m, nominal)
    for t in terms[1:]:
        e = e + term_value(t, m, nominal)
    return e


def design_error(concept, ms: list, nominal, ospec) -> float:
    """Eq. 34: the mean of the errors at the operating cases (max and min load)."""
    if len(ms) == 1:
        return load_error(concept, ms[0], nominal, ospec)
    return 0.5 * load_error(concept, ms[0], nominal, ospec) + 0.5 * load_error(concept, ms[1], nominal, ospec)


def works(concept, ms: list, ospec, own_condition: bool = True) -> bool:
    """A design works at every case: the constraints hold and (unless own_condition is False) the
    concept's own conditions too (for the crane's dcv: the CBV ≥ 95 % open at steady lowering,
    which the mean ξ̄_cbv of eq. 33 cannot tell, since it includes the ramps)."""
    if not all(feasible(m, ospec) for m in ms):
        return False
    return not own_condition or all(conditions(concept, ms, ospec).values())


def conditions(concept, ms: list, ospec) -> dict[str, bool]:
    """Each of the concept's own conditions, held at every case."""
    return {b.name: all(m is not None and b.holds(m) for m in ms) for b in ospec.concepts[concept].works}
