"""Results in the measured-data format (`name [unit]` columns, time first), written (read back by read/data.py)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import HydroError
from ..compile.model import signal_quantity
from ..units import column_unit

FORMATS = ("csv", "mat", "h5", "parquet")   # `--format`; h5 and parquet need the `formats` extra


def result_columns(sol) -> list[tuple[str, str, np.ndarray]]:
    """(name, unit, values in that unit): time, every declared input and output, every state."""
    return [(n, u, read(0, None)) for n, u, read in column_readers(sol)]


def column_readers(sol) -> list[tuple[str, str, object]]:
    """(name, unit, read(a, b) -> rows a..b in that unit) of result_columns: a long run's file is
    written by blocks of rows, never held whole."""
    model = sol.model
    out = [("time", "s", lambda a, b: sol.t[a:b])]
    for sig in [*model.spec.inputs.values(), *model.spec.outputs.values()]:
        unit, k = column_unit(signal_quantity(model, sig.ref), sig.unit if sig.unit != "-" else "")
        out.append((sig.name, unit or "-", lambda a, b, n=sig.name, k=k: k * sol.read(n, a, b)))
    for i, name in enumerate(model.layout.states):
        unit, k = column_unit(model.layout.state_quantity[i])
        out.append((name, unit or "-", lambda a, b, n=name, k=k: k * sol.read(n, a, b)))
    return out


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
    meta = {"circuit": sol.model.spec.name, "circuit_hash": circuit_hash(sol)}
    tmp = path.with_name(path.name + ".tmp")
    if fmt == "csv":
        cols = column_readers(sol)
        _csv(tmp, cols, sol.t.size)
    else:
        cols = result_columns(sol)
        {"mat": _mat, "h5": _h5, "parquet": _parquet}[fmt](tmp, cols, meta)
    tmp.replace(path)
    return [f"{n} [{u}]" for n, u, _ in cols]


CSV_BLOCK = 100_000   # rows formatted at a time (savetxt writes row by row: the same text as at once)


def _csv(path, readers, rows: int) -> None:
    with path.open("w", newline="") as fh:
        fh.write(",".join(f"{n} [{u}]" for n, u, _ in readers) + "\n")
        for a in range(0, rows, CSV_BLOCK):
            b = min(a + CSV_BLOCK, rows)
            np.savetxt(fh, np.column_stack([read(a, b) for _, _, read in readers]), delimiter=",", fmt="%.8g")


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
    from ..errors import HydroWarning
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
