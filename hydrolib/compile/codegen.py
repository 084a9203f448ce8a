"""Turns generated source into a module: numba-compiled and cached on disk, or plain Python.

Both are the same text; only `jit` differs. Only checked identifiers and indices reach the text
(component, net and parameter names never do), so a circuit file cannot inject code.
"""
from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
from pathlib import Path

from ..cache import cache_dir

# looked up, not imported: numba costs 0.2 s to import and the C library (csolver.py) may do without it
HAVE_NUMBA = importlib.util.find_spec("numba") is not None and os.environ.get("HYDRO_NO_NUMBA", "") == ""

_TEMPLATE = Path(__file__).parents[1] / "solve" / "rodas.py"

HEADER_COMPILED = """import math
import numpy as np
import numba
from numba import prange
jit = numba.njit(cache=True, error_model="numpy")
jit_parallel = numba.njit(cache=True, error_model="numpy", parallel=True)
"""
HEADER_PLAIN = """import math
import numpy as np
prange = range
def jit(f):
    return f
jit_parallel = jit
"""


def full_source(source: str, compiled: bool) -> str:
    template = _TEMPLATE.read_text().split("# --- template begins ---", 1)[1]
    return (HEADER_COMPILED if compiled else HEADER_PLAIN) + "\n" + source + "\n" + template


def load(source: str, compiled: bool):
    text = full_source(source, compiled)
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    name = f"hydro_gen_{digest}_{'nb' if compiled else 'py'}"
    if name in sys.modules:
        return sys.modules[name]
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.py"
    if not path.exists() or path.read_text() != text:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)  # atomic: parallel workers never see half a file
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
