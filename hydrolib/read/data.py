"""Measured data in (`name [unit]` columns, time first, as hydro writes its results): read and checked."""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..errors import HydroError
from ..units import OffsetUnit, _dims, si_factor


MIN_ROWS = 3   # a data file is a time series: fewer samples cannot be compared with a simulation


class Columns(dict):
    """{name: (unit, values in SI)}, and `lines`: the file's line of each data row (blank lines
    and the header counted), so that an error names the line an editor shows."""
    lines: np.ndarray


def read_data(path: str | Path) -> Columns:
    """A measured-data CSV: {name: (unit, values in SI)}, with 'time'. NaN (or empty) marks a
    missing value; inf, duplicate columns, a time column in another unit are errors at file:row."""
    from .yamlsrc import decode
    path = Path(path)
    try:
        if path.is_dir():
            raise HydroError("is a folder, not a data file", str(path))
        text = decode(path.read_bytes(), str(path), None) if path.stat().st_size < 200_000_000 else None
    except OSError as exc:
        raise HydroError(f"cannot read data ({exc.strerror})", str(path)) from None
    if text is None:
        raise HydroError("is larger than 200 MB; split the experiment into files", str(path))
    rows = [(i, r) for i, r in enumerate(csv.reader(text.splitlines()), start=1) if r]   # (line, fields)
    if not rows:
        raise HydroError("the data file is empty", str(path))
    names, units = _header(rows[0][1], path)
    values = _values(rows[1:], names, path)
    out = Columns()
    out.lines = np.array([i for i, _ in rows[1:]])
    for j, (n, u) in enumerate(zip(names, units)):
        try:
            k = 1.0 if u in ("-", "") else si_factor(u)
        except OffsetUnit as exc:
            raise HydroError(f"column '{n}': {exc}", f"{path}:1") from None
        except ValueError:
            raise HydroError(f"column '{n}': cannot read the unit '{u}'", f"{path}:1") from None
        out[n] = (u, values[:, j] * k)
        big = np.nonzero(np.abs(out[n][1]) > 1e15)[0]   # SI: 1e10 bar, 1e15 m — a corrupt field
        if big.size:
            raise HydroError(f"column '{n}': {values[big[0], j]:g} {u} is not a plausible measurement",
                             f"{path}:{rows[1:][big[0]][0]}")
    _check_time(out["time"][1], path, out.lines)
    for j, n in enumerate(names[1:], start=1):
        if not np.isfinite(values[:, j]).any():
            raise HydroError(f"column '{n}' holds no number at all", f"{path}:{out.lines[0]}")
    return out


def _header(head_row, path):
    names, units = [], []
    for j, head in enumerate(head_row):
        head = head.strip()
        if not (head.endswith("]") and " [" in head):
            raise HydroError(f"column {j + 1} header {head!r} is not 'name [unit]'", f"{path}:1")
        n, u = head[:-1].split(" [", 1)
        n = n.strip()
        if n in names:
            raise HydroError(f"column '{n}' appears twice (columns {names.index(n) + 1} and {j + 1})", f"{path}:1")
        names.append(n)
        units.append(u.strip())
    if names[0] != "time":
        raise HydroError("the first column must be 'time [s]'", f"{path}:1")
    try:
        ok = units[0] in ("s", "") or _dims(units[0]) == _dims("s")
    except Exception:  # noqa: BLE001 - pint's own error for a unit it cannot read
        ok = False
    if not ok:
        raise HydroError(f"column 'time' is in '{units[0]}', not a time", f"{path}:1")
    return names, units


def _values(rows, names, path) -> np.ndarray:
    if len(rows) < MIN_ROWS:
        raise HydroError(f"{len(rows)} data rows; a time series needs at least {MIN_ROWS}",
                         f"{path}:{rows[-1][0] if rows else 1}")
    values = np.full((len(rows), len(names)), np.nan)
    for k, (i, row) in enumerate(rows):
        if len(row) != len(names):
            raise HydroError(f"row has {len(row)} fields, the header {len(names)}", f"{path}:{i}")
        for j, field in enumerate(row):
            field = field.strip()
            if field and field.lower() != "nan":
                try:
                    values[k, j] = float(field)
                except ValueError:
                    raise HydroError(f"column '{names[j]}': '{field}' is not a number", f"{path}:{i}") from None
                if not math.isfinite(values[k, j]):
                    raise HydroError(f"column '{names[j]}': '{field}' is not finite (leave the field empty for "
                                     "a missing value)", f"{path}:{i}")
    return values


def _check_time(t, path, lines) -> None:
    if not np.isfinite(t).all():
        i = int(np.nonzero(~np.isfinite(t))[0][0])
        raise HydroError("column 'time': a missing time", f"{path}:{lines[i]}")
    bad = np.nonzero(~(np.diff(t) > 0))[0]
    if bad.size:
        line = lines[bad[0] + 1]
        raise HydroError(f"column 'time': time does not increase strictly (line {line}, after line "
                         f"{lines[bad[0]]})", f"{path}:{line}")
    if t[-1] - t[0] > 1e5:
        raise HydroError(f"column 'time' spans {t[-1] - t[0]:.3g} s; hydro simulates at most 1e5 s", f"{path}:{lines[-1]}")
