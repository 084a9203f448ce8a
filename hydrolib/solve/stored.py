"""A long run's results kept on disk, one file per column, read when a column is asked for.

`hydro simulate --t-end 1e4` at 100 Hz is 10⁶ rows of every state and record: 350 MB for the
crane, 1 GB for the loader crane. The integrator writes them chunk by chunk into a folder of its
own (a file per column, appended), so a run's memory is a chunk whatever its length; a metric, a
figure or a warning then reads the one column it needs (8 bytes a row), and the results file is
written from the columns by blocks of rows.
"""
from __future__ import annotations

import shutil
import tempfile
import weakref
from pathlib import Path

import numpy as np

from ..cache import cache_dir

CHUNK_ROWS = 50_000   # rows integrated, observed and appended at a time (a chunk of 44 columns: 18 MB)


class DiskColumns:
    """(rows × columns) of doubles as one file per column; indexed like the array it stands for
    where the results' readers index it: [:, j], [:, [j, k]], [-1] (the last row), .shape."""

    def __init__(self, n_cols: int, folder: Path):
        self.folder, self.n_cols, self.rows = folder, n_cols, 0
        self._files = [open(folder / f"{j}.f8", "ab") for j in range(n_cols)]

    def append(self, block: np.ndarray) -> None:
        """Rows appended (a chunk: rows × n_cols)."""
        for j, fh in enumerate(self._files):
            np.ascontiguousarray(block[:, j], dtype=np.float64).tofile(fh)
        self.rows += block.shape[0]

    def close(self) -> None:
        for fh in self._files:
            fh.close()

    @property
    def shape(self) -> tuple[int, int]:
        return self.rows, self.n_cols

    def column(self, j: int, a: int = 0, b: int | None = None) -> np.ndarray:
        b = self.rows if b is None else min(b, self.rows)
        return np.fromfile(self.folder / f"{j}.f8", dtype=np.float64, count=max(0, b - a), offset=8 * a)

    def __getitem__(self, key):
        if isinstance(key, (int, np.integer)):   # one row
            k = int(key) % self.rows
            return np.array([self.column(j, k, k + 1)[0] for j in range(self.n_cols)])
        rows, cols = key
        if not (isinstance(rows, slice) and rows == slice(None)):
            raise IndexError("a stored run is read a column at a time: [:, j]")
        if isinstance(cols, (int, np.integer)):
            return self.column(int(cols))
        return np.column_stack([self.column(int(j)) for j in cols])


def run_folder() -> Path:
    """A folder for one run's columns, removed with the solution that reads it (weakref.finalize)."""
    base = cache_dir() / "runs"
    base.mkdir(parents=True, exist_ok=True)
    return Path(tempfile.mkdtemp(prefix="run-", dir=base))


def remove_with(owner, folder: Path) -> None:
    weakref.finalize(owner, shutil.rmtree, folder, True)
