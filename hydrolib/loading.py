"""A circuit file in, a compiled model out: the first step of every command (and of every Dask
worker, which loads the circuit itself). Kept apart from `api` so that the modules `api` calls
can load a model without importing `api` back."""
from __future__ import annotations

from .read.circuit import load_circuit
from .compile.compiler import compile_circuit


def load_model(path, sets: dict[str, str] | None = None):
    """Load and compile a circuit, and read every section of it (a typo in any is an error here,
    whichever command loads it); `sets` are `--set` overrides (text, unit optional)."""
    from .analyses.sections import section_errors
    from .read.circuit import CircuitErrors
    spec = load_circuit(path, sets)
    model = compile_circuit(spec)
    errors = section_errors(model)
    if errors:
        raise CircuitErrors(errors)
    values = {n: p.value for n, p in spec.parameters.items()}
    return model, values
