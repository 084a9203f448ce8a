"""The component library described for people (`hydro components`), from the declarations."""
from __future__ import annotations

import inspect

from .circuit import datasheet_of, did_you_mean, table_key_of
from ..component import REGISTRY
from ..errors import HydroError
from ..units import display_unit, fmt


def types() -> list[tuple[str, str]]:
    return [(t, c.doc) for t, c in sorted(REGISTRY.items())]


def describe(type_: str) -> dict:
    cls = REGISTRY.get(type_)
    if cls is None:
        raise HydroError(f"unknown component type '{type_}'{did_you_mean(type_, REGISTRY)}")
    ports = [(p.name, p.domain, p.role or "-", "optional" if p.optional else "required", p.doc) for p in cls.ports]
    params = [(p.name, display_unit(p.quantity)[0] or "-", "required" if p.default is None else
               f"as {p.default}" if isinstance(p.default, str) else fmt(p.default, p.quantity),
               p.group, p.doc) for p in cls.all_params()]
    for t in cls.tables:
        params.append((t.name if t.name == table_key_of(cls) else f"{table_key_of(cls)}.{t.name}", "table", "required", "tables",
                       t.doc))
    for key, options in cls.choices.items():
        params.append((key, "choice", options[0], "options", f"one of {', '.join(options)}"))
    for cv, (q, dp) in datasheet_of(cls).items():
        params.append((f"{q} + {dp}", "datasheet", "-", "sizing", f"instead of {cv}: Cv = Q/sqrt(Δp) (eq. 6)"))
    effects = [(e.name, ", ".join(p.name for p in e.params) or "-", e.doc) for e in cls.effects]
    states = [(s.name, display_unit(s.quantity)[0] or "-", s.doc) for s in cls.states]
    sections = [("ports", ("port", "domain", "role", "", "doc"), ports),
                ("parameters", ("name", "unit", "default", "group", "doc"), params)]
    if states:
        sections.append(("states", ("state", "unit", "doc"), states))
    if effects:
        sections.append(("effects (switch on with effects: [name] or {name: {param: value}})",
                         ("effect", "parameters", "what it adds"), effects))
    equations = [(fn.__name__, " ".join(inspect.getdoc(fn).split())) for fn in cls.kernels if inspect.getdoc(fn)]
    if cls.__doc__:
        equations.insert(0, ("model", " ".join(inspect.getdoc(cls).split())))
    if equations:
        sections.append(("equations (the model and its kernels)", ("", "what it computes"), equations))
    return {"type": type_, "doc": cls.doc, "sections": sections}
