"""Simulations of designs at given loads: cached, logged as they finish, run on all cores or on Dask.

Every simulation is one row of `evaluations.csv`, written and flushed as soon as it is done, so an
interrupted run loses nothing; resuming reads the rows back into the cache and the (seeded,
deterministic) optimiser replays them without simulating again. Floats are written with repr, so a
resumed run sees bit-identical numbers and ends with the same result as an uninterrupted one.
"""
from __future__ import annotations

import csv
import math
from functools import lru_cache
from pathlib import Path
from typing import Callable

from ..errors import HydroError

METRICS = (("oscillation", "O [bar^2*s]"), ("p2_ss_max", "p2_ss_max [bar]"),
           ("p3_ss_max", "p3_ss_max [bar]"), ("xi_cbv_mean", "xi_cbv_mean [-]"),
           ("xi_cbv_ss_min", "xi_cbv_ss_min [-]"))


def run_metrics(model, values_list: list[dict]) -> list[dict | None]:
    """Design metrics (eq. 30-33) of each parameter set, simulated in parallel; None if it failed."""
    from ..metrics import solution_metrics
    from ..simulate import simulate_batch
    return [None if s is None else solution_metrics(s) for s in simulate_batch(model, values_list)]


class LocalBackend:
    """All cores of this machine: numba threads over one batch."""

    def __init__(self, model, workers: int | None = None, chunk: int = 8):
        import numba
        if workers:
            numba.set_num_threads(max(1, min(workers, numba.config.NUMBA_NUM_THREADS)))
        self.model, self.chunk = model, chunk

    def run(self, values_list, done: Callable[[int, dict | None], None]) -> None:
        for a in range(0, len(values_list), self.chunk):
            for i, m in enumerate(run_metrics(self.model, values_list[a:a + self.chunk])):
                done(a + i, m)


@lru_cache(maxsize=4)
def _worker_model(path: str, sets: tuple):
    from ..api import load_model
    return load_model(path, dict(sets))[0]


def remote_metrics(path: str, sets: tuple, values: dict) -> dict | None:
    """One simulation on a Dask worker (the compiled code comes from its disk cache)."""
    return run_metrics(_worker_model(path, sets), [values])[0]


class DaskBackend:
    """A Dask distributed cluster at `address` (or a Client given directly, e.g. a LocalCluster)."""

    def __init__(self, address, circuit_path, sets: dict | None):
        try:
            from distributed import Client
        except ImportError:
            raise HydroError("--scheduler needs Dask: pip install 'hydro[dask]'") from None
        self.client = address if hasattr(address, "submit") else Client(address)
        self.path, self.sets = str(Path(circuit_path).resolve()), tuple(sorted((sets or {}).items()))

    def run(self, values_list, done) -> None:
        from distributed import as_completed
        futures = {self.client.submit(remote_metrics, self.path, self.sets, v, pure=False): i
                   for i, v in enumerate(values_list)}
        for fut in as_completed(futures):
            done(futures[fut], fut.result())


class Evaluator:
    """Metrics of (design, load) pairs: from the cache, or simulated and appended to the log."""

    def __init__(self, model, base: dict, names: tuple[str, ...], load: str, log: Path | None,
                 resume: bool = False, backend=None, progress: Callable[[int], None] | None = None):
        self.model, self.base, self.names, self.load = model, dict(base), names, load
        self.backend = backend or LocalBackend(model)
        self.cache: dict[tuple, dict | None] = {}
        self.progress, self.simulated, self.log = progress, 0, log
        self.header = [*names, f"{load} [kg]", *(h for _, h in METRICS), "status"]
        if log is not None:
            log.parent.mkdir(parents=True, exist_ok=True)
            if resume and log.exists():
                self._read(log)
            else:
                with log.open("w", newline="") as fh:
                    csv.writer(fh).writerow(self.header)

    def key(self, design: dict, load: float) -> tuple:
        return (*(float(design[n]) for n in self.names), float(load))

    def metrics(self, pairs: list[tuple[dict, float]]) -> list[dict | None]:
        keys = [self.key(d, ld) for d, ld in pairs]
        todo = list(dict.fromkeys(k for k in keys if k not in self.cache))
        if todo:
            values = [{**self.base, **dict(zip(self.names, k[:-1])), self.load: k[-1]} for k in todo]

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
        row += ["nan"] * len(METRICS) if m is None else [repr(float(m[f])) for f, _ in METRICS]
        row.append("failed" if m is None else "ok")
        with self.log.open("a", newline="") as fh:
            csv.writer(fh).writerow(row)

    def _read(self, log: Path):
        with log.open(newline="") as fh:
            rows = list(csv.reader(fh))
        if not rows or rows[0] != self.header:
            raise HydroError(f"{log}: cannot resume, its header is not {','.join(self.header)}")
        k, good = len(self.names) + 1, [rows[0]]
        for line, row in enumerate(rows[1:], start=2):
            if len(row) != len(self.header):
                continue  # a row cut short by the interruption: simulate it again
            good.append(row)
            try:
                key = tuple(float(x) for x in row[:k])
                vals = [float(x) for x in row[k:k + len(METRICS)]]
            except ValueError:
                raise HydroError(f"{log}:{line}: not a number in this row") from None
            ok = row[-1] == "ok" and all(math.isfinite(v) for v in vals)
            self.cache[key] = {f: v for (f, _), v in zip(METRICS, vals)} if ok else None
        with log.open("w", newline="") as fh:  # without the cut row, so appends start on a new line
            csv.writer(fh).writerows(good)
