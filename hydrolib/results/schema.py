"""A JSON Schema (draft 2020-12) of the circuit format, made from the component registry and the
sections' own key tables, so an editor's YAML support completes and checks a circuit as it is
typed (`hydro schema`). It knows names and shapes: which sections, which keys, which component
types and their parameters, choices and effects. Units, nets and values in range are hydro's to
check when it reads the file; the schema never refuses what hydro reads."""
from __future__ import annotations

from ..read.circuit import datasheet_of, in_components, table_key_of

NAME = "^[A-Za-z_][A-Za-z0-9_]{0,63}$"
VALUE = {"type": ["string", "number"], "description": "a value with its unit ('210 bar'), a bare number, or $parameter"}


def _keys(table: dict, values=None) -> dict:
    """An object of exactly these keys, each described by its table entry."""
    props = {k: {"description": v if isinstance(v, str) else str(v[-1])} for k, v in table.items()}
    if values is not None:
        for k in props:
            props[k].update(values)
    return {"type": "object", "properties": props, "additionalProperties": False}


def _component(cls) -> dict:
    props = {"type": {"const": cls.type}, "doc": {"type": "string"},
             **{p.name: {**VALUE, "description": p.doc} for p in cls.params},
             **{k: {**VALUE, "description": f"instead of {cv}"} for cv, pair in datasheet_of(cls).items() for k in pair},
             **{k: {"enum": list(v), "description": f"one of {', '.join(v)}"} for k, v in cls.choices.items()}}
    if cls.tables:
        props[table_key_of(cls)] = {"description": "; ".join(t.doc for t in cls.tables)}
    if cls.effects:
        props["effects"] = {"type": "object", "additionalProperties": False, "properties": {
            e.name: {"description": e.doc, **_keys({p.name: p.doc for p in e.params}, VALUE)} for e in cls.effects}}
    return {"if": {"properties": {"type": {"const": cls.type}}, "required": ["type"]},
            "then": {"properties": props, "additionalProperties": False}}


def circuit_schema() -> dict:
    from ..analyses.calibrate.spec import SETTINGS as CALIBRATION
    from ..analyses.metrics import KEYS as METRIC, KINDS
    from ..analyses.optimize.problem import SETTINGS as OPTIMIZE
    from ..analyses.robustness import SETTINGS as ROBUSTNESS
    from ..analyses.sizing import INPUTS
    from ..component import REGISTRY
    from ..read.solver_section import KEYS as SOLVER
    types = sorted(t for t, c in REGISTRY.items() if in_components(c))
    fluid = _component(REGISTRY["fluid"])["then"]
    fluid["properties"].pop("type")
    metric = _keys(METRIC)
    metric["properties"]["kind"] = {"enum": list(KINDS)}
    signal = {"type": ["string", "object"], "properties": {"signal": {"type": "string"}, "net": {"type": "string"},
              "unit": {"type": "string"}, "doc": {"type": "string"}, "derivative_of": {"type": "string"}},
              "additionalProperties": False}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://hydro.invalid/circuit.schema.json",
        "title": "hydro circuit",
        "type": "object", "additionalProperties": False, "required": ["components", "connections"],
        "properties": {
            "name": {"type": "string", "pattern": NAME}, "description": {"type": "string"},
            "fluid": fluid,
            "parameters": {"type": "object", "additionalProperties": {"anyOf": [VALUE, {
                "type": "object", "required": ["value"], "additionalProperties": False,
                "properties": {"value": VALUE, "doc": {"type": "string"}}}]}},
            "components": {"type": "object", "propertyNames": {"pattern": NAME},
                           "additionalProperties": {"type": "object", "required": ["type"],
                                                    "properties": {"type": {"enum": types}},
                                                    "allOf": [_component(REGISTRY[t]) for t in types]}},
            "connections": {"type": "object", "additionalProperties": {
                "type": "array", "items": {"type": "string", "pattern": r"^[A-Za-z_]\w*\.[A-Za-z_]\w*$"}}},
            "inputs": {"type": "object", "additionalProperties": signal},
            "outputs": {"type": "object", "additionalProperties": signal},
            "initial": {"type": "object", "additionalProperties": VALUE},
            "metrics": {"type": "object", "properties": {"t_end": VALUE}, "additionalProperties": metric},
            "sizing": {"type": "object", "properties": {k: {"description": str(v[-1])} for k, v in INPUTS.items()},
                       "additionalProperties": {"type": "object", "propertyNames": {"enum": list(INPUTS)}}},
            "optimize": _keys(OPTIMIZE), "calibration": _keys(CALIBRATION), "robustness": _keys(ROBUSTNESS),
            "ratings": {"type": "object", "additionalProperties": VALUE},
            "solver": _keys({k: q or "{QUANTITY: value}" for k, q in SOLVER.items()}),
            "phases": {"type": "object", "additionalProperties": {"type": "array", "minItems": 2, "maxItems": 2}},
        }}
