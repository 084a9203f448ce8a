"""Write the calibrated circuit: the original file with effects switched on and fitted values
written in, runnable as is (`hydro simulate DIR/<circuit>.calibrated.yaml`).

ruamel.yaml's round trip keeps the user's comments, key order and `$parameter` bindings: a fitted
component parameter that is bound to a circuit parameter is written into that parameter."""
from __future__ import annotations

import datetime as _dt
import io
from pathlib import Path

from ...units import QUANTITIES, display_unit, to_si


def format_value(value: float, quantity: str, *, exact: bool = True) -> str | float:
    """'295.3 bar' in the engineering unit when the loader reads that unit, else in SI.

    `exact`: the fewest digits (6 at least, for a person) that hydro reads back as the same float,
    so that a calibrated file simulates the fitted numbers to the last bit; the comment lines
    use 6 digits."""
    unit, k = display_unit(quantity)
    if not unit:
        return float(value) if exact else float(f"{value:.6g}")
    candidates = [f"{value * k:.{d}g} {unit}" for d in ((6, 10, 13, 15, 16, 17) if exact else (6,))]
    candidates += [f"{value!r} {QUANTITIES[quantity][0]}"]
    for text in candidates:
        try:
            back = to_si(text, quantity)
        except ValueError:
            continue
        if not exact or back == value:
            return text
    return candidates[-1]


def _shown(text: str) -> str:
    """A file name as it may appear in a comment line: no newline or control character gets in."""
    return text if text.isprintable() else repr(text)


def calibrated_circuit(source_path, fitted: dict[str, tuple[float, str, float]], effects: list[tuple[str, str]],
                       data_files: list[str], out_path: Path, bindings: dict[str, str] | None = None) -> Path:
    """fitted: name -> (value SI, quantity, stderr SI); effects: (component, effect) to switch on;
    bindings: qualified parameter -> the circuit parameter it is bound to (only if bound alone)."""
    from ruamel.yaml import YAML
    rt = YAML()
    rt.preserve_quotes = True
    rt.width = 4096
    data = rt.load(Path(source_path).read_text(encoding="utf-8-sig"))
    for comp, effect in effects:
        _effects_of(data, comp).setdefault(effect, {})
    notes = []
    for name, (value, quantity, stderr) in fitted.items():
        text = format_value(value, quantity)
        notes.append(f"#   {name} = {format_value(value, quantity, exact=False)} (± {format_value(stderr, quantity, exact=False) if stderr == stderr else 'n/a'})")
        name = (bindings or {}).get(name, name)   # bound to $psi: the fitted value goes into psi
        parts = name.split(".")
        if len(parts) == 1:
            body = data.setdefault("parameters", {}).get(name)
            if isinstance(body, dict):
                body["value"] = text
            else:
                data["parameters"][name] = text
        elif len(parts) == 2:
            _body(data, parts[0])[parts[1]] = text
        else:
            comp, effect, param = parts
            effs = _effects_of(data, comp)
            if not isinstance(effs.get(effect), dict):
                effs[effect] = {}
            effs[effect][param] = text
    header = [f"# Calibrated by hydro calibrate on {_dt.date.today().isoformat()} from {_shown(Path(source_path).name)}",
              f"# against {', '.join(_shown(Path(f).name) for f in data_files)}.",
              f"# Effects switched on: {', '.join(f'{c}.{e}' for c, e in effects) or 'none'}. Fitted values:",
              *notes, ""]
    buf = io.StringIO()
    rt.dump(data, buf)
    out_path.write_text("\n".join(header) + buf.getvalue())
    return out_path


def _body(data, comp) -> dict:
    if comp == "fluid":
        return data.setdefault("fluid", {})
    return data["components"][comp]


def _effects_of(data, comp) -> dict:
    body = _body(data, comp)
    if not isinstance(body.get("effects"), dict):
        body["effects"] = {}
    return body["effects"]
