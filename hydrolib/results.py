"""Results in the measured-data format (`name [unit]` columns, time first), written and read back."""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from .errors import HydroError
from .units import display_unit

CSV_UNIT = {"pressure": "bar", "flow": "l/min", "length": "m", "angle": "rad", "force": "N"}


def _unit(quantity: str, override: str = "") -> tuple[str, float]:
    """(unit, factor): value_in_unit = factor * value_SI."""
    unit = override or CSV_UNIT.get(quantity) or (display_unit(quantity)[0] if quantity != "any" else "")
    if unit in ("", "-"):
        return "-", 1.0
    return unit, 1.0 / _si_factor(unit)


def signal_quantity(model, ref: str) -> str:
    lay = model.layout
    if ref in lay.state_index:
        return lay.state_quantity[lay.state_index[ref]]
    if ref in lay.records:
        return lay.record_quantity[lay.records.index(ref)]
    return "any"


def write_results(sol, path: Path) -> list[str]:
    """time, every declared input and output, every state; returns the header."""
    model = sol.model
    cols = [("time", "s", 1.0, sol.t)]
    for sig in [*model.spec.inputs.values(), *model.spec.outputs.values()]:
        unit, k = _unit(signal_quantity(model, sig.ref), sig.unit if sig.unit != "-" else "")
        cols.append((sig.name, unit or "-", k, sol[sig.name]))
    for i, name in enumerate(model.layout.states):
        unit, k = _unit(model.layout.state_quantity[i])
        cols.append((name, unit or "-", k, sol.y[:, i]))
    header = [f"{n} [{u}]" for n, u, _, _ in cols]
    data = np.column_stack([k * v for _, _, k, v in cols])
    tmp = path.with_suffix(".tmp")
    with tmp.open("w", newline="") as fh:
        fh.write(",".join(header) + "\n")
        np.savetxt(fh, data, delimiter=",", fmt="%.8g")
    tmp.replace(path)
    return header


def read_data(path: str | Path) -> dict[str, tuple[str, np.ndarray]]:
    """A measured-data CSV: {name: (unit, values in SI)}, with 'time'. NaN marks missing values."""
    path = Path(path)
    try:
        rows = list(csv.reader(path.open()))
    except OSError as exc:
        raise HydroError(f"cannot read data ({exc.strerror})", str(path)) from None
    if not rows:
        raise HydroError("the data file is empty", str(path))
    names, units = [], []
    for j, head in enumerate(rows[0]):
        head = head.strip()
        if not (head.endswith("]") and " [" in head):
            raise HydroError(f"column {j + 1} header '{head}' is not 'name [unit]'", f"{path}:1")
        n, u = head[:-1].split(" [", 1)
        names.append(n.strip())
        units.append(u.strip())
    if names[0] != "time":
        raise HydroError("the first column must be 'time [s]'", f"{path}:1")
    values = np.full((len(rows) - 1, len(names)), np.nan)
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(names):
            raise HydroError(f"row has {len(row)} fields, the header {len(names)}", f"{path}:{i}")
        for j, field in enumerate(row):
            field = field.strip()
            if field and field.lower() != "nan":
                try:
                    values[i - 2, j] = float(field)
                except ValueError:
                    raise HydroError(f"column '{names[j]}': '{field}' is not a number", f"{path}:{i}") from None
    out = {}
    for j, (n, u) in enumerate(zip(names, units)):
        try:
            k = 1.0 if u in ("-", "") else _si_factor(u)
        except ValueError:
            raise HydroError(f"column '{n}': cannot read the unit '{u}'", f"{path}:1") from None
        out[n] = (u, values[:, j] * k)
    t = out["time"][1]
    bad = np.nonzero(~(np.diff(t) > 0))[0]
    if bad.size:
        raise HydroError(f"column 'time': time does not increase strictly (row {bad[0] + 3})", f"{path}:{bad[0] + 3}")
    return out


def _si_factor(unit: str) -> float:
    from .units import registry
    try:
        k = float(registry().Quantity(1.0, unit).to_base_units().magnitude)
    except Exception as exc:  # pint raises its own errors for unknown or malformed units
        raise ValueError(unit) from exc
    if not math.isfinite(k):
        raise ValueError(unit)
    return k
