"""`hydro size`: the components' own design rules (section 4) applied to a circuit's `sizing:` section.

Each component contributes its rules (its `sizing_rules()` hook): the cylinder its area, force and
buckling rules, a valve its rated flow and Cv, the CBV its crack pressure and pilot ratio, and so
on. Rules share facts (the piston area, the required flow) through the context: a rule that needs
a fact nobody has provided yet waits for the next pass; one whose sizing input is missing, or whose
fact never comes, is reported as not applied, with what it lacks. No code here knows a type name.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..rules import Missing, Result, did_you_mean, si_at  # noqa: F401  (Result, Missing: for rules written here)
from ..design_rules import (crack_pressure_min, feedforward_gain, flow_coefficient, max_flow,  # noqa: F401
                           max_velocity, natural_frequency, next_rated, pilot_ratio_max,
                           piston_diameter_min, rod_diameter_min)
from ..errors import HydroError
from ..component import hook   # sizing_rules(): a component's rules of section 4, callables rule(ctx) on a Sizing
from ..units import fmt

INPUTS = {  # sizing input -> (quantity, what needs it); a list-valued input is marked by its type
    "max_force": ("force", "eq. 1-2, 22, 25"), "efficiency": ("dimensionless", "eq. 1, 25"),
    "inlet_pressure": ("pressure", "eq. 1"), "return_pressure": ("pressure", "eq. 1"),
    "buckling_safety": ("dimensionless", "eq. 2"), "youngs_modulus": ("pressure", "eq. 2"),
    "buckling_length": ("length", "eq. 2, without a mechanism that gives it"),
    "rod_side_margin": ("pressure", "eq. 25"), "crack_factor": ("dimensionless", "eq. 22"),
    "valve_sizes": (list, "flow", "eq. 20"), "pilot_ratios": (list, "dimensionless", "eq. 25"),
    "load_cases": (list, "mass", "eq. 21, Fig. 9"),
    "cbv_datasheet": (dict, ("flow", "pressure_drop"), "eq. 6"),
    "max_velocity": ("velocity", "eq. 3, without a velocity reference that gives it"),
    "relief_margin": ("pressure", "a relief valve's setting above the working (inlet) pressure"),
    "accumulator_pressures": (list, "pressure", "an accumulator's size: lowest and highest working pressure"),
    "accumulator_oil_volume": ("volume", "an accumulator's size: the oil it must deliver between them"),
    "simultaneous": (list, "names", "a pump feeding several functions: the ones that run at once"),
    "duty": ("duty", "a pump feeding several functions: {ROW: {FUNCTION: share of its full speed}} of the cycle"),
    "max_shaft_speed": ("shaft_speed", "a rotating load's torque and a motor's flow: the speed it turns at"),
    "acceleration_time": ("time", "a rotating load's torque: the time it takes to reach its speed"),
}


@dataclass
class Sizing:
    """What the rules read (inputs in SI, shared facts) and write (results, notes, figures)."""
    spec: object
    raw: dict
    results: dict = field(default_factory=dict)
    order: dict = field(default_factory=dict)
    owner: dict = field(default_factory=dict)
    facts: dict = field(default_factory=dict)     # name -> {component: value}
    notes: list = field(default_factory=list)
    figures: dict = field(default_factory=dict)   # figure name -> data for plots
    parsed: dict = field(default_factory=dict)    # inputs read so far (rules retry across passes)
    comp: object = None   # whose rules run: its own subsection of inputs, and its neighbours' facts, first
    settled: bool = False   # every rule that reads no other's all_facts has run (see settle)

    def settle(self) -> None:
        """A rule that sums or compares what every component provides (all_facts: a pump for its
        functions, a main relief over the loads) calls this first: it runs once all the others have."""
        if not self.settled:
            raise Missing("the other rules first")

    def _scope(self, key) -> tuple[dict, tuple]:
        """Where an input is read for the running component: its own subsection (`sizing: {jib_cyl:
        {max_force: 35 kN}}`, a machine with several functions), else the section's top level."""
        own = self.raw.get(self.comp.name) if self.comp is not None else None
        if isinstance(own, dict) and key in own:
            return own, ("sizing", self.comp.name)
        return self.raw, ("sizing",)

    def has(self, key, own: bool = False) -> bool:
        """Whether the running component's inputs hold `key` (own: in its own subsection)."""
        table, path = self._scope(key)
        return key in table and (not own or len(path) > 1)

    def input(self, key):
        """A sizing input in SI; Missing (with the equation that needs it) if the section lacks it."""
        table, path = self._scope(key)
        if path + (key,) not in self.parsed:
            self.parsed[path + (key,)] = self._read(key, table, path)
        return self.parsed[path + (key,)]

    def _read(self, key, table, path):
        spec = INPUTS[key]
        if key not in table:
            raise Missing(f"sizing input '{key}' ({_what(spec)}), needed by {spec[-1]}")
        src, value = self.spec.source, table[key]
        if spec[0] == "duty":
            return self._duty(value, path + (key,))
        if spec[0] is list and spec[1] == "names":
            if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
                raise src.error((*path, key), f"'{key}' is a list of component names")
            for i, v in enumerate(value):
                if v not in self.spec.components:
                    raise src.error((*path, key, i), f"'{v}' is not a component of this circuit"
                                    + did_you_mean(v, self.spec.components))
                if v in value[:i]:
                    raise src.error((*path, key, i), f"'{v}' is named twice in '{key}': a function runs once")
            return list(value)
        if spec[0] is list:
            if not isinstance(value, list) or not value:
                raise src.error((*path, key), f"'{key}' is a list of {spec[1]}s")
            xs = [si_at(src, (*path, key, i), v, spec[1]) for i, v in enumerate(value)]
            for i, x in enumerate(xs):
                if not (math.isfinite(x) and x > 0):
                    raise src.error((*path, key, i), f"'{key}' holds positive values only, got {value[i]!r}")
            return xs
        if spec[0] is dict:
            if not isinstance(value, dict) or set(value) != set(spec[1]):
                raise src.error((*path, key), f"'{key}' is {{{', '.join(spec[1])}}}")
            pair = (si_at(src, (*path, key, "flow"), value["flow"], "flow"),
                    si_at(src, (*path, key, "pressure_drop"), value["pressure_drop"], "pressure"))
            if not all(math.isfinite(x) and x > 0 for x in pair):
                raise src.error((*path, key), f"'{key}' needs a positive flow and pressure drop")
            return pair
        x = si_at(src, (*path, key), value, spec[0])
        if not (math.isfinite(x) and x > 0) and key not in ("return_pressure",):
            raise src.error((*path, key), f"'{key}' must be positive, got {value!r}")
        return x

    def _duty(self, value, path) -> dict[str, dict[str, float]]:
        """{row: {function: share}}: which functions run together and at what share of their full
        speed (a function is a component whose rules give a required flow: a cylinder, a motor)."""
        src = self.spec.source
        if not isinstance(value, dict) or not value:
            raise src.error(path, "'duty' is {ROW: {FUNCTION: share, ...}, ...}: which functions run together")
        out = {}
        for row, shares in value.items():
            if not isinstance(shares, dict) or not shares:
                raise src.error((*path, row), f"duty row '{row}' is {{FUNCTION: share of its full speed, ...}}")
            out[row] = {}
            for name, share in shares.items():
                if name not in self.spec.components:
                    raise src.error((*path, row, name), f"'{name}' is not a component of this circuit"
                                    + did_you_mean(name, self.spec.components))
                x = si_at(src, (*path, row, name), share, "dimensionless")
                if not 0 < x <= 1:
                    raise src.error((*path, row, name), f"a share of the full speed lies in (0, 1], got {share!r}")
                out[row][name] = x
        return out

    def provide(self, comp, name, value) -> None:
        self.facts.setdefault(name, {})[comp.name] = value

    def all_facts(self, name) -> dict:
        """{component: value} of every component that provided `name` (a pump's functions)."""
        return dict(self.facts.get(name, {}))

    def fact(self, name):
        """A fact one component provided; Missing if none (yet) or several did (say which). Where
        several did, the one on a net of the running component's is its own (the lift cylinder's
        equivalent mass is the load on its rod, not the jib's)."""
        have = self.facts.get(name, {})
        if len(have) > 1 and self.comp is not None:
            near = {c for ports in self.spec.nets.values() if any(c0 == self.comp.name for c0, _ in ports)
                    for c, _ in ports}
            have = {k: v for k, v in have.items() if k in near} or have
        if len(have) == 1:
            return next(iter(have.values()))
        if not have:
            raise Missing(f"'{name}', which no component in the circuit provides")
        raise Missing(f"one '{name}', but {', '.join(have)} each provide one (size one machine at a time)")

    def add(self, comp, name, result: Result, order: float) -> None:
        """A result by its rule's name; qualified by component where two components give one."""
        if name in self.owner and self.owner[name] != comp.name:
            first = self.owner.pop(name)
            self.results[f"{first}.{name}"] = self.results.pop(name)
            self.order[f"{first}.{name}"] = self.order.pop(name)
            self.owner[f"{first}.{name}"] = first
        if any(k.endswith(f".{name}") for k in self.owner):
            name = f"{comp.name}.{name}"
        self.results[name], self.order[name], self.owner[name] = result, order, comp.name


def _what(spec) -> str:
    if spec[0] == "duty":
        return "a duty table"
    if spec[0] is list:
        return f"a list of {spec[1]}s"
    if spec[0] is dict:
        return "{" + ", ".join(spec[1]) + "}"
    return spec[0].replace("_", " ")


def size_circuit(spec) -> tuple[dict[str, Result], list[str], dict, list[str]]:
    """Every component's rules. Returns results by name (in equation order), reading notes,
    figure data, and what did not apply (with the reason)."""
    src, sec = spec.source, spec.sections.get("sizing")
    if not isinstance(sec, dict):
        raise HydroError("no 'sizing:' section; hydro size needs design inputs (see circuits/crane.yaml)",
                         src.filename)
    ctx = read_sizing(spec)
    pending = [(c, rule) for c in [spec.fluid, *spec.components.values()] for rule in hook(c, "sizing_rules", list)()]
    missing: dict = {}
    while pending:
        left = []
        for comp, rule in pending:
            ctx.comp = comp
            try:
                rule(ctx)
            except Missing as why:
                left.append((comp, rule))
                missing[(comp.name, rule.__name__)] = str(why)
        if len(left) == len(pending) and ctx.settled:
            break
        ctx.settled = ctx.settled or len(left) == len(pending)
        pending = left
    _judge(ctx.results)
    results = dict(sorted(ctx.results.items(), key=lambda kv: ctx.order[kv[0]]))
    why = [f"{c.name} ({c.type}): {rule.__name__.strip('_').replace('_', ' ')} needs {missing[(c.name, rule.__name__)]}"
           for c, rule in pending]
    return results, list(dict.fromkeys(ctx.notes)), ctx.figures, why   # a note once, for all alike


def read_sizing(spec) -> Sizing:
    """The `sizing:` section read whole: every key known (an input, or a component's name with its
    own inputs), every input in its unit and meaning; the context the rules then run in."""
    src, sec = spec.source, spec.sections["sizing"]
    for key, value in sec.items():
        if key in spec.components and isinstance(value, dict):   # one component's own inputs
            for k in value:
                if k not in INPUTS:
                    raise src.error(("sizing", key, k), f"unknown sizing input '{k}'{did_you_mean(k, INPUTS)}; "
                                    f"inputs: {', '.join(INPUTS)}")
        elif key not in INPUTS:
            raise src.error(("sizing", key), f"unknown sizing input '{key}'"
                            f"{did_you_mean(key, [*INPUTS, *spec.components])} (or a component's name with its own "
                            f"inputs); inputs: {', '.join(INPUTS)}")
    ctx = Sizing(spec, sec)
    _read_all(ctx, sec)
    return ctx


def _read_all(ctx, sec) -> None:
    """Every input the section gives, read now for its unit and meaning, whether a rule of this
    circuit reads it or not (a wrong unit is a mistake either way)."""
    for key, value in sec.items():
        scoped = key in ctx.spec.components and isinstance(value, dict)
        for k in (value if scoped else [key]):
            path = ("sizing", key) if scoped else ("sizing",)
            ctx.parsed[path + (k,)] = ctx._read(k, value if scoped else sec, path)


def _judge(r):
    """ok: declared meets required (≥ for minima, ≤ for maxima, ≈ 2 % for values)."""
    for res in r.values():
        if res.declared is None or res.ok is not None:
            continue
        if res.kind == "min":
            res.ok = res.declared >= res.value * (1 - 1e-9)
        elif res.kind == "max":
            res.ok = res.declared <= res.value * (1 + 1e-9)
        else:
            res.ok = abs(res.declared - res.value) <= 0.02 * abs(res.value)
