"""Results in the measured-data format (`name [unit]` columns, time first), written and read back."""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from .errors import HydroError
from .units import _dims, display_unit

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


FORMATS = ("csv", "mat", "h5", "parquet")   # `--format`; h5 and parquet need the `formats` extra


def result_columns(sol) -> list[tuple[str, str, np.ndarray]]:
    """(name, unit, values in that unit): time, every declared input and output, every state."""
    model = sol.model
    cols = [("time", "s", 1.0, sol.t)]
    for sig in [*model.spec.inputs.values(), *model.spec.outputs.values()]:
        unit, k = _unit(signal_quantity(model, sig.ref), sig.unit if sig.unit != "-" else "")
        cols.append((sig.name, unit or "-", k, sol[sig.name]))
    for i, name in enumerate(model.layout.states):
        unit, k = _unit(model.layout.state_quantity[i])
        cols.append((name, unit or "-", k, sol.y[:, i]))
    return [(n, u, k * v) for n, u, k, v in cols]


def circuit_hash(sol) -> str:
    """sha256 of the circuit file and the parameter values it ran with: which run made these numbers."""
    import hashlib
    h = hashlib.sha256()
    try:
        h.update(Path(sol.model.spec.source.filename).read_bytes())
    except OSError:   # a circuit given as text
        h.update(sol.model.spec.name.encode())
    h.update(np.asarray(sol.theta, float).tobytes())
    return h.hexdigest()


def write_results(sol, path: Path, fmt: str = "csv") -> list[str]:
    """The result columns in one of FORMATS, written atomically; returns the CSV-style header.
    Every format carries each column's unit and the circuit's hash (CSV: in a trailing comment-free
    header, `name [unit]`; the others: as metadata)."""
    cols = result_columns(sol)
    meta = {"circuit": sol.model.spec.name, "circuit_hash": circuit_hash(sol)}
    tmp = path.with_name(path.name + ".tmp")
    {"csv": _csv, "mat": _mat, "h5": _h5, "parquet": _parquet}[fmt](tmp, cols, meta)
    tmp.replace(path)
    return [f"{n} [{u}]" for n, u, _ in cols]


def _csv(path, cols, meta) -> None:
    with path.open("w", newline="") as fh:
        fh.write(",".join(f"{n} [{u}]" for n, u, _ in cols) + "\n")
        np.savetxt(fh, np.column_stack([v for _, _, v in cols]), delimiter=",", fmt="%.8g")


MAT_RESERVED = ("units", "names", "variables", "circuit", "circuit_hash")   # the file's own variables
MAT_LENGTH = 63   # MATLAB's namelengthmax


def mat_names(names: list[str]) -> list[str]:
    """A MATLAB variable per signal, one-to-one: piston_side.p -> piston_side_p. A name MATLAB cannot
    hold (a leading '_', over 63 characters) or that another signal or the file's own variables
    already took is suffixed (_2, _3, ...); the file's `names` and `variables` give the mapping back."""
    out, taken = [], set(MAT_RESERVED)
    for name in names:
        base = name.replace(".", "_")
        base = ("x" + base if base.startswith("_") else base)[:MAT_LENGTH]
        var, k = base, 1
        while var in taken:
            k += 1
            var = f"{base[:MAT_LENGTH - len(str(k)) - 1]}_{k}"
        taken.add(var)
        out.append(var)
    return out


def _mat(path, cols, meta) -> None:
    import warnings
    from scipy.io import savemat
    from .errors import HydroWarning
    names = [n for n, _, _ in cols]
    variables = mat_names(names)
    moved = [f"'{n}' as '{v}'" for n, v in zip(names, variables) if v != n.replace(".", "_")]
    if moved:
        warnings.warn(HydroWarning(f"{path.name.removesuffix('.tmp')}: MATLAB cannot hold every name as it is; "
                                   f"written {', '.join(moved)} (the file's 'names' and 'variables' map them)"))
    data = {v: c for v, (_, _, c) in zip(variables, cols)}
    data["units"] = {v: u for v, (_, u, _) in zip(variables, cols)}
    data["names"] = np.array(names, dtype=object)   # the signals' own names, in column order
    data["variables"] = np.array(variables, dtype=object)
    data.update(meta)
    with path.open("wb") as fh:
        savemat(fh, data, do_compression=True, long_field_names=True)


def _optional(module: str, fmt: str):
    import importlib
    try:
        return importlib.import_module(module)
    except ImportError:
        raise HydroError(f"--format {fmt} needs {module}: pip install 'hydro[formats]'") from None


def _h5(path, cols, meta) -> None:
    h5py = _optional("h5py", "h5")
    with h5py.File(path, "w") as f:
        f.attrs.update(meta)
        for n, u, v in cols:
            f.create_dataset(n, data=v).attrs["unit"] = u


def _parquet(path, cols, meta) -> None:
    pa, pq = _optional("pyarrow", "parquet"), _optional("pyarrow.parquet", "parquet")
    fields = [pa.field(n, pa.float64(), metadata={"unit": u}) for n, u, _ in cols]
    table = pa.Table.from_arrays([pa.array(v) for _, _, v in cols], schema=pa.schema(fields, metadata=meta))
    pq.write_table(table, path)


MIN_ROWS = 3   # a data file is a time series: fewer samples cannot be compared with a simulation


def read_data(path: str | Path) -> dict[str, tuple[str, np.ndarray]]:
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
    out = {}
    for j, (n, u) in enumerate(zip(names, units)):
        try:
            k = 1.0 if u in ("-", "") else _si_factor(u)
        except OffsetUnit as exc:
            raise HydroError(f"column '{n}': {exc}", f"{path}:1") from None
        except ValueError:
            raise HydroError(f"column '{n}': cannot read the unit '{u}'", f"{path}:1") from None
        out[n] = (u, values[:, j] * k)
        big = np.nonzero(np.abs(out[n][1]) > 1e15)[0]   # SI: 1e10 bar, 1e15 m — a corrupt field
        if big.size:
            raise HydroError(f"column '{n}': {values[big[0], j]:g} {u} is not a plausible measurement",
                             f"{path}:{rows[1:][big[0]][0]}")
    _check_time(out["time"][1], path)
    for j, n in enumerate(names[1:], start=1):
        if not np.isfinite(values[:, j]).any():
            raise HydroError(f"column '{n}' holds no number at all", f"{path}:2")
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


def _check_time(t, path) -> None:
    if not np.isfinite(t).all():
        i = int(np.nonzero(~np.isfinite(t))[0][0])
        raise HydroError("column 'time': a missing time", f"{path}:{i + 2}")
    bad = np.nonzero(~(np.diff(t) > 0))[0]
    if bad.size:
        raise HydroError(f"column 'time': time does not increase strictly (row {bad[0] + 3})", f"{path}:{bad[0] + 3}")
    if t[-1] - t[0] > 1e5:
        raise HydroError(f"column 'time' spans {t[-1] - t[0]:.3g} s; hydro simulates at most 1e5 s", f"{path}:{len(t) + 1}")


class OffsetUnit(ValueError):
    """A unit whose zero is not SI's (degC, degF): no factor converts it, so it is refused."""


def _si_factor(unit: str) -> float:
    """SI per unit, for values converted by a factor alone (data columns, outputs, figures)."""
    from .units import base_si, unit_factor
    try:
        k = unit_factor(unit)
        zero = base_si(f"0 {unit}")
    except Exception as exc:  # pint raises its own errors for unknown or malformed units
        raise ValueError(unit) from exc
    if not math.isfinite(k):
        raise ValueError(unit)
    if zero != 0.0:   # 20 degC by its factor would be 5483 K: refused, never converted quietly
        raise OffsetUnit(f"'{unit}' does not start at SI's zero (0 {unit} = {zero:g} in SI): write it in "
                         "an absolute unit (K for a temperature)")
    return k
