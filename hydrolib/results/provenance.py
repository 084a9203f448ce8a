"""Every component parameter of a compiled circuit, in engineering units, with where it came from.

The source is read from the circuit file itself: the comment on a value's line says "(ref)" for the
reference page, a table, equation or section for the paper, "(chosen)" for a documented choice,
"datasheet" for a datasheet point; a value not in the file is the library default; a value a
calibration fitted is "fitted".
"""
from __future__ import annotations

import re
from pathlib import Path

from ..read.circuit import datasheet_of
from ..units import fmt

PAPER = re.compile(r"\b(Table|eq\.|Eq\.|section|Fig\.|paper)\b")


def classify(comment: str) -> str:
    if "(ref)" in comment:
        return "reference page"
    if "(chosen)" in comment:
        return "chosen"
    if "datasheet" in comment.lower():
        return "datasheet"
    if PAPER.search(comment):
        return "paper"
    return "declared"


def _comment(lines: list[str], line: int | None) -> str:
    if line is None or not 0 < line <= len(lines):
        return ""
    text = lines[line - 1]
    return text.split("#", 1)[1].strip() if "#" in text else ""


def parameter_rows(model, fitted: dict[str, str] | None = None, sets: dict[str, str] | None = None) -> list[dict]:
    """One row per parameter in use: component, type, parameter, value (display unit), source, note.

    `fitted` maps fitted names (component.param or circuit parameters) to their fitted value as
    text: those rows show the fitted value, and the declared one in the note. `sets` are the
    command line's --set NAME=VALUE: those rows say so, and what the file declares."""
    spec, lay = model.spec, model.layout
    fitted, sets = fitted or {}, sets or {}
    src = spec.source
    lines = Path(src.filename).read_text().splitlines() if Path(src.filename).exists() else []
    rows = []
    for comp in [spec.fluid, *spec.components.values()]:
        base = ("fluid",) if comp.name == "fluid" else ("components", comp.name)
        for p in comp.all_params():
            q = f"{comp.name}.{p.name}"
            if q not in lay.param_index:
                continue
            if "." in p.name:   # an effect's parameter: shown only when the effect is on
                eff = p.name.split(".")[0]
                if lay.theta0[lay.param_index[f"{comp.name}.{eff}.on"]] < 0.5:
                    continue
                path = base + ("effects", eff, p.name.split(".")[1])
            else:
                path = base + (p.name,)
            pos = src.positions.get(path)
            raw = _raw(src.data, path)
            bound = next((c for c, qs in lay.bindings.items() if q in qs), None)
            comment = _comment(lines, pos[0] if pos else None)
            if bound:
                cpos = src.positions.get(("parameters", bound))
                comment = comment or _comment(lines, cpos[0] if cpos else None) or spec.parameters[bound].doc
            value = fmt(lay.theta0[lay.param_index[q]], p.quantity)
            datasheet = _datasheet(comp, p.name, src, base)
            key = q if q in fitted else bound if bound in fitted else None
            given = q if q in sets else bound if bound in sets else None
            if key:
                source, comment, value = "fitted", f"declared {value}; " + (comment or p.doc), fitted[key]
            elif given:
                declared = _raw(src.data, ("parameters", bound)) if given == bound else raw
                declared = declared.get("value") if isinstance(declared, dict) else declared
                source = "--set"
                comment = f"--set {given}={sets[given]}; the file: {declared if declared is not None else 'library default'}"
            elif pos is None and datasheet:
                line_comment = _comment(lines, src.positions[base + (datasheet.split()[1],)][0])
                source, comment = "datasheet", "; ".join(x for x in (datasheet, line_comment) if x)
            elif pos is None:
                source = "library default"
            else:
                source = classify(comment)
            rows.append({"component": comp.name, "type": comp.type, "parameter": p.name, "value": value,
                         "source": source, "note": (f"${bound}; " if isinstance(raw, str) and raw.startswith("$") else "")
                         + (comment or p.doc)})
    return rows


def _datasheet(comp, name, src, base) -> str:
    """'from nominal_flow at nominal_pressure_drop (eq. 6)' if the file gave this Cv as a datasheet point."""
    pair = datasheet_of(comp).get(name)
    if pair and base + (pair[0],) in src.positions:
        return f"from {pair[0]} at {pair[1]} (eq. 6)"
    return ""


def _raw(data, path):
    for k in path:
        if not isinstance(data, dict) or k not in data:
            return None
        data = data[k]
    return data
