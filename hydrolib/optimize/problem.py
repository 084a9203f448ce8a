"""The paper's design problem (section 5): variables, concepts, and the error e of eq. 32-34.

A design is (ψ, Cv_BT); it is simulated at the maximum and at a minimum load. Per load the error is
eq. 32 (O/O_nom) or, for the concept `dcv`, eq. 33 (which also asks for a CBV held fully open).
A violated implicit constraint (steady p3 or p2 above its limit) or a failed simulation sets that
load's error to e = 1. Eq. 34 averages the two loads.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

from ..circuit import si_at
from ..errors import HydroError

CONCEPTS = {
    "cbv+dcv": "throttling with the CBV and the DCV return edge (eq. 32)",
    "dcv": "CBV forced fully open, throttling with the DCV return edge (eq. 33)",
    "classical": "throttling with the CBV only: ψ varies, the return edge stays as declared (eq. 32)",
}


@dataclass(frozen=True)
class Variable:
    name: str                       # a circuit parameter
    lo: float
    hi: float
    values: tuple[float, ...] | None = None   # a discrete set (evaluated at the nearest value)


@dataclass(frozen=True)
class OptimizeSpec:
    variables: tuple[Variable, ...]
    load: str = "mass"              # the circuit parameter carrying the load [kg]
    max_load: float = 5000.0
    min_load: float = 3000.0
    load_step: float = 500.0
    p3_limit: float = 180e5         # [Pa]
    p2_limit: float = 250e5         # [Pa]
    forced_open: float = 0.95       # least steady CBV opening that counts as "forced open" (concept dcv)
    tolerance: float = 1e-3
    max_evaluations: int = 120
    seed: int = 1
    restarts: int = 1               # independent complexes per optimisation; the paper runs one
    initial: dict = field(default_factory=dict)   # the initial design (circuit values): O_nom

    def with_(self, **kw) -> "OptimizeSpec":
        return replace(self, **{k: v for k, v in kw.items() if v is not None})

    def for_concept(self, concept: str) -> tuple[Variable, ...]:
        """The classical concept keeps the return edge as declared: only ψ is free."""
        if concept == "classical":
            return tuple(v for v in self.variables if v.values is not None)
        return self.variables


def read_optimize_spec(spec) -> OptimizeSpec:
    """The circuit's `optimize:` section in SI, every error at its file:line."""
    src, sec = spec.source, spec.sections.get("optimize")
    if not isinstance(sec, dict):
        raise HydroError("no 'optimize:' section; hydro optimize needs the design variables of section 5",
                         src.filename)
    raw = sec.get("variables")
    if not isinstance(raw, dict) or not raw:
        raise src.error(("optimize",), "missing 'variables' (circuit parameters with a range or a set of values)")
    variables = []
    for name, body in raw.items():
        where = ("optimize", "variables", name)
        if name not in spec.parameters:
            raise src.error(where, f"'{name}' is not a circuit parameter (have: {', '.join(spec.parameters)})")
        q = spec.parameters[name].quantity
        if isinstance(body, dict) and "values" in body:
            vals = tuple(sorted(si_at(src, where + ("values", i), v, q) for i, v in enumerate(body["values"])))
            variables.append(Variable(name, vals[0], vals[-1], vals))
        elif isinstance(body, dict) and {"min", "max"} <= set(body):
            lo, hi = si_at(src, where + ("min",), body["min"], q), si_at(src, where + ("max",), body["max"], q)
            if not lo < hi:
                raise src.error(where, f"min must be below max for '{name}'")
            variables.append(Variable(name, lo, hi))
        else:
            raise src.error(where, f"variable '{name}' needs {{values: [...]}} or {{min: ..., max: ...}}")
    load = sec.get("load", "mass")
    if load not in spec.parameters:
        raise src.error(("optimize", "load"), f"'{load}' is not a circuit parameter")
    get = lambda key, q, d: si_at(src, ("optimize", key), sec[key], q) if key in sec else d  # noqa: E731
    unknown = set(sec) - {"variables", "load", "max_load", "min_load", "load_step", "p3_ss_limit",
                          "p2_ss_limit", "forced_open", "tolerance", "max_evaluations", "seed", "restarts"}
    if unknown:
        k = sorted(unknown)[0]
        raise src.error(("optimize", k), f"unknown optimize setting '{k}'")
    return OptimizeSpec(
        tuple(variables), load, get("max_load", "mass", 5000.0), get("min_load", "mass", 3000.0),
        get("load_step", "mass", 500.0), get("p3_ss_limit", "pressure", 180e5),
        get("p2_ss_limit", "pressure", 250e5), get("forced_open", "dimensionless", 0.95),
        get("tolerance", "dimensionless", 1e-3), _count(src, sec, "max_evaluations", 120),
        _count(src, sec, "seed", 1, low=0), _count(src, sec, "restarts", 1),
        {n: p.value for n, p in spec.parameters.items()})


def _count(src, sec, key, default, low=1) -> int:
    v = sec.get(key, default)
    if not isinstance(v, int) or isinstance(v, bool) or v < low:
        raise src.error(("optimize", key), f"'{key}' must be a whole number ≥ {low}, got {v!r}")
    return v


def override_variables(spec, ospec: OptimizeSpec, options: list[str] | None) -> OptimizeSpec:
    """--variable NAME=LO:HI (continuous) or NAME=V1,V2,... (a discrete set), units optional."""
    from ..units import to_si
    if not options:
        return ospec
    variables = {v.name: v for v in ospec.variables}
    for text in options:
        name, _, rng = (x.strip() for x in text.partition("="))
        if name not in spec.parameters or not rng:
            raise HydroError(f"--variable {text}: expected NAME=LO:HI or NAME=V1,V2,... with NAME a circuit "
                             f"parameter ({', '.join(spec.parameters)})")
        q = spec.parameters[name].quantity
        try:
            if ":" in rng:
                lo, hi = (to_si(x.strip(), q, allow_bare=True) for x in rng.split(":"))
                if not lo < hi:
                    raise ValueError("LO must be below HI")
                variables[name] = Variable(name, lo, hi)
            else:
                vals = tuple(sorted(to_si(x.strip(), q, allow_bare=True) for x in rng.split(",")))
                variables[name] = Variable(name, vals[0], vals[-1], vals)
        except ValueError as exc:
            raise HydroError(f"--variable {text}: {exc}") from None
    return replace(ospec, variables=tuple(variables.values()))


def feasible(m: dict | None, ospec: OptimizeSpec) -> bool:
    """The implicit constraints of section 5.3 at one load (a failed simulation is infeasible)."""
    return m is not None and m["p3_ss_max"] * 1e5 <= ospec.p3_limit and m["p2_ss_max"] * 1e5 <= ospec.p2_limit


def load_error(concept: str, m: dict | None, o_nom: float, ospec: OptimizeSpec) -> float:
    """e at one load: eq. 32, or eq. 33 for concept dcv; 1 if a constraint is violated."""
    if not feasible(m, ospec):
        return 1.0
    e = m["oscillation"] / o_nom
    if concept == "dcv":
        e = 0.5 * e + 0.5 * (1.0 - m["xi_cbv_mean"])
    return e


def design_error(concept, m_max, m_min, o_nom, ospec) -> float:
    """Eq. 34: the mean of the errors at the maximum and at the minimum load."""
    return 0.5 * load_error(concept, m_max, o_nom, ospec) + 0.5 * load_error(concept, m_min, o_nom, ospec)


def works(concept, m_max, m_min, ospec, own_condition: bool = True) -> bool:
    """A design works at both loads: the implicit constraints hold, and for concept dcv (unless
    own_condition is False) the CBV is really forced open: its opening stays ≥ ospec.forced_open
    throughout the constant-speed lowering. (The mean ξ̄_cbv of eq. 33 cannot tell: it includes
    the ramps, where even a forced-open CBV is still opening.)"""
    if not (feasible(m_max, ospec) and feasible(m_min, ospec)):
        return False
    if concept == "dcv" and own_condition:
        return forced_open(m_max, m_min, ospec.forced_open)
    return True


def forced_open(m_max: dict | None, m_min: dict | None, threshold: float) -> bool:
    """The CBV stays at least `threshold` open through the steady lowering at both loads."""
    return bool(m_max and m_min) and min(m_max["xi_cbv_ss_min"], m_min["xi_cbv_ss_min"]) >= threshold
