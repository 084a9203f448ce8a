"""Dask, for `--scheduler ADDRESS`: work beyond this machine's cores.

A task carries plain values only (parameter sets, fit jobs); each worker loads the circuit and the
data itself, from the same paths, once per worker (compiled code comes from its disk cache). So
the circuit and data files must be at those paths on every worker: a shared folder, or the same
checkout on each machine.
"""
from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from ..errors import HydroError

CONNECT_TIMEOUT = "10s"   # an unreachable scheduler is an error in seconds, not distributed's 30 s


def client(address):
    """A distributed Client at `address`, or `address` itself if it is a Client already (tests give
    a LocalCluster's)."""
    if hasattr(address, "submit"):
        return address
    try:
        from distributed import Client
    except ImportError:
        raise HydroError("--scheduler needs Dask: pip install 'hydro[dask]'") from None
    try:
        return Client(address, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as exc:
        raise HydroError(f"--scheduler: cannot reach a Dask scheduler at '{address}' ({exc})") from None


def release(cl, address) -> None:
    """Close a client that `client(address)` opened (one given in is its owner's to close): left
    open, it tries to reconnect while its cluster shuts down."""
    if cl is not address:
        cl.close()


def task_paths(circuit_path, sets: dict | None, data_files=()) -> tuple:
    """What identifies a worker's circuit: absolute paths and the sorted --set overrides."""
    return (str(Path(circuit_path).resolve()), tuple(sorted((sets or {}).items())),
            tuple(str(Path(f).resolve()) for f in data_files))


@lru_cache(maxsize=4)
def worker_model(path: str, sets: tuple):
    """A worker's compiled circuit, loaded once per circuit and overrides."""
    from ..loading import load_model
    return load_model(path, dict(sets))[0]


@lru_cache(maxsize=4)
def worker_experiments(path: str, sets: tuple, data_files: tuple):
    """A worker's measured records for the circuit, read once."""
    from .calibrate.data import load_experiments
    return load_experiments(worker_model(path, sets), list(data_files))


def each_completed(cl, fn, items, *args, done=None) -> list:
    """fn(*args, item) for every item on the cluster, results in the items' order; done(i, result)
    as item i finishes."""
    from distributed import as_completed
    futures = {cl.submit(fn, *args, item, pure=False): i for i, item in enumerate(items)}
    out = [None] * len(futures)
    for fut in as_completed(futures):
        i = futures[fut]
        out[i] = fut.result()
        if done is not None:
            done(i, out[i])
    return out
