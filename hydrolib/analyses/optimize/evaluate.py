"""Simulations of designs at given loads: cached, logged as they finish, run on all cores or on Dask.

Every simulation is one row of `evaluations.csv`, written and flushed as soon as it is done, so an
interrupted run loses nothing; resuming reads the rows back into the cache and the (seeded,
deterministic) optimiser replays them without simulating again. Floats are written with repr, so a
resumed run sees bit-identical numbers and ends with the same result as an uninterrupted one.
"""
from __future__ import annotations

import csv
import math
import zlib
from functools import lru_cache
from pathlib import Path
from typing import Callable

from ...errors import HydroError
from ...folder_lock import folder_lock, release

def run_metrics(model, values_list: list[dict], metrics=None) -> list[dict | None]:
    """The declared metrics of each parameter set, simulated in parallel; None if it failed."""
    from ..metrics import evaluate, read_metrics, signals_of
    from ...solve.simulate import simulate_batch
    metrics = read_metrics(model) if metrics is None else metrics
    sols = simulate_batch(model, values_list, keep=signals_of(metrics))   # only what the metrics read
    return [None if s is None else _or_none(evaluate, s, metrics) for s in sols]


def _or_none(fn, *args):
    """A design whose metrics are not finite counts as a failed simulation (e = penalty)."""
    try:
        return fn(*args)
    except HydroError:
        return None


class LocalBackend:
    """All cores of this machine (or `workers` of them) over one batch."""

    def __init__(self, model, workers: int | None = None, chunk: int = 8):
        from ...solve.simulate import set_workers
        set_workers(workers)
        self.model, self.chunk = model, chunk
        from ..metrics import read_metrics
        self.metrics = read_metrics(model)

    def close(self) -> None:
        """Nothing to release: the batch threads are kept."""

    def run(self, values_list, done: Callable[[int, dict | None], None]) -> None:
        for a in range(0, len(values_list), self.chunk):
            for i, m in enumerate(run_metrics(self.model, values_list[a:a + self.chunk], self.metrics)):
                done(a + i, m)


@lru_cache(maxsize=4)
def _worker_metrics(path: str, sets: tuple):
    """A worker's declared metrics of the circuit, read once."""
    from ..cluster import worker_model
    from ..metrics import read_metrics
    return read_metrics(worker_model(path, sets))


def remote_metrics(path: str, sets: tuple, values: dict) -> dict | None:
    """One simulation on a Dask worker (the compiled code comes from its disk cache)."""
    from ..cluster import worker_model
    return run_metrics(worker_model(path, sets), [values], _worker_metrics(path, sets))[0]


class DaskBackend:
    """A Dask distributed cluster at `address` (or a Client given directly, e.g. a LocalCluster)."""

    def __init__(self, address, circuit_path, sets: dict | None):
        from ..cluster import client, task_paths
        self.address, self.client = address, client(address)
        self.path, self.sets, _ = task_paths(circuit_path, sets)

    def close(self) -> None:
        from ..cluster import release
        release(self.client, self.address)

    def run(self, values_list, done) -> None:
        from ..cluster import each_completed
        each_completed(self.client, remote_metrics, values_list, self.path, self.sets, done=done)


class Evaluator:
    """Metrics of (design, load) pairs: from the cache, or simulated and appended to the log."""

    def __init__(self, model, base: dict, names: tuple[str, ...], load: str | None, log: Path | None,
                 resume: bool = False, backend=None, progress: Callable[[int], None] | None = None):
        from ..metrics import read_metrics
        self.model, self.base, self.names, self.load = model, dict(base), names, load
        self.backend = backend or LocalBackend(model)
        self.cache: dict[tuple, dict | None] = {}
        self.progress, self.simulated, self.log = progress, 0, log
        metrics = read_metrics(model)
        self.metric_names = list(metrics)
        columns = [*names] + ([_column(model, load)] if load else [])
        units = {m.name: m.reported_unit.replace("²", "^2").replace("·", "*") for m in metrics.values()}
        self.header = [*columns, *(f"{n} [{units[n]}]" for n in self.metric_names), "status", "crc32"]
        if log is not None:
            log.parent.mkdir(parents=True, exist_ok=True)
            self.lock = folder_lock(log.parent)
            if resume and log.exists():
                self._read(log)
            else:
                if log.exists():   # a finished or abandoned run: kept, not overwritten
                    log.replace(log.with_name("evaluations.previous.csv"))
                with log.open("w", newline="") as fh:
                    csv.writer(fh).writerow(self.header)

    def close(self) -> None:
        """Release the folder's lock (also released when the process ends, however it ends) and the
        backend's cluster client."""
        self.backend.close()
        lock = getattr(self, "lock", None)
        if lock is not None:   # removed while still held: a run that ends leaves no lock file behind
            release(lock)
            self.lock = None

    def key(self, design: dict, load: float | None) -> tuple:
        return (*(float(design[n]) for n in self.names), *(() if self.load is None else (float(load),)))

    def values(self, key: tuple) -> dict:
        n = len(self.names)
        case = {} if self.load is None else {self.load: key[n]}
        return {**self.base, **dict(zip(self.names, key[:n])), **case}

    def metrics(self, pairs: list[tuple[dict, float | None]]) -> list[dict | None]:
        keys = [self.key(d, ld) for d, ld in pairs]
        todo = list(dict.fromkeys(k for k in keys if k not in self.cache))
        if todo:
            values = [self.values(k) for k in todo]

            def done(i, m):
                self.cache[todo[i]] = m
                self._append(todo[i], m)
                self.simulated += 1
                if self.progress:
                    self.progress(1)
            self.backend.run(values, done)
        return [self.cache[k] for k in keys]

    def _append(self, key, m):
        if self.log is None:
            return
        row = [repr(x) for x in key]
        row += ["nan"] * len(self.metric_names) if m is None else [repr(float(m[f])) for f in self.metric_names]
        row.append("failed" if m is None else "ok")
        row.append(_crc(row))
        with self.log.open("a", newline="") as fh:
            csv.writer(fh).writerow(row)   # one write per row; the checksum catches a torn one

    def _read(self, log: Path):
        with log.open(newline="") as fh:
            rows = list(csv.reader(fh))
        if not rows or rows[0] != self.header:
            raise HydroError(f"{log}: cannot resume, its header is not {','.join(self.header)}")
        k, good = len(self.names) + (self.load is not None), [rows[0]]
        for line, row in enumerate(rows[1:], start=2):
            if len(row) != len(self.header) or row[-1] != _crc(row[:-1]):
                continue  # a row torn by an interruption, or altered: simulated again, never misread
            good.append(row)
            try:
                key = tuple(float(x) for x in row[:k])
                vals = [float(x) for x in row[k:k + len(self.metric_names)]]
            except ValueError:
                raise HydroError(f"{log}:{line}: not a number in this row") from None
            ok = row[-2] == "ok" and all(math.isfinite(v) for v in vals)
            self.cache[key] = dict(zip(self.metric_names, vals)) if ok else None
        tmp = log.with_suffix(".csv.tmp")   # without the torn rows, so appends start on a new line;
        with tmp.open("w", newline="") as fh:   # written aside and renamed: a kill now loses nothing
            csv.writer(fh).writerows(good)
        tmp.replace(log)


def _crc(row: list[str]) -> str:
    """A row's checksum: a torn or edited row fails it (a cut inside a number still parses)."""
    return f"{zlib.crc32(','.join(row).encode()):08x}"


def _column(model, name: str) -> str:
    """A parameter's CSV column: its name and SI unit (values are written in SI, with repr)."""
    from ...units import si_unit
    return f"{name} [{si_unit(model.spec.parameters[name].quantity)}]"
