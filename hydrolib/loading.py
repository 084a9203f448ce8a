"""A circuit file in, a compiled model out: the first step of every command (and of every Dask
worker, which loads the circuit itself). Kept apart from `api` so that the modules `api` calls
can load a model without importing `api` back."""
from __future__ import annotations

from .read.circuit import load_circuit
from .compile.compiler import compile_circuit


def load_model(path, sets: dict[str, str] | None = None):
    """Load and compile a circuit; `sets` are `--set` overrides (text, unit optional)."""
    spec = load_circuit(path, sets)
    model = compile_circuit(spec)
    values = {n: p.value for n, p in spec.parameters.items()}
    return model, values
