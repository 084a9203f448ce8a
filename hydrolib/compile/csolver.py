"""The circuit and its integrator as one C library: what `simulate` runs when a C compiler is here.

Why: numba compiles the integrator anew with every circuit's right-hand side (about 13 s of CPU
for the crane, on every structural edit) and costs about 0.4 s to import. The same generated
source and the same integrator (solve/rodas.py), both translated to C (ctranslate.py), with the
C glue that allocates and runs batches (solve/rodas.c), compile with cc in a fraction of a second
and load through ctypes, with no import cost. The numbers are the numba module's to the last bit
(tests/test_csolver.py); without a compiler, or with HYDRO_BACKEND=numba, the numba module runs.

The library is cached beside the numba cache under the hash of its C text and the compiler line,
written under a temporary name and renamed, so parallel runs never load half a file.
"""
from __future__ import annotations

import ast
import ctypes
import hashlib
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np

from ..cache import cache_dir
from ..errors import HydroError, HydroWarning
from .ctranslate import Refused, translate, translate_integrator

_TEMPLATE = Path(__file__).parents[1] / "solve" / "rodas.c"
_TABLEAU = Path(__file__).parents[1] / "solve" / "rodas.py"
# -O3: 10.7 ms a crane cycle against 12.6 at -O2 (vectorised stage sums; bench/bench_crane.py).
# -fno-math-errno lets sqrt inline (it changes errno only, never a value). No -march, no -ffast-math,
# no contraction into FMA: the numba module's arithmetic, bit for bit (tests/test_csolver.py).
FLAGS = ["-O3", "-fno-math-errno", "-ffp-contract=off", "-shared", "-fPIC", "-std=c99"]

_D = ctypes.POINTER(ctypes.c_double)
_L, _F = ctypes.c_long, ctypes.c_double


def compiler() -> str | None:
    """The C compiler to use, or None (HYDRO_BACKEND=numba asks for none)."""
    if os.environ.get("HYDRO_BACKEND", "").lower() == "numba":
        return None
    return shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")


def _c_array(name: str, a: np.ndarray, ctype: str) -> str:
    flat = np.asarray(a).ravel()
    body = ", ".join(str(int(x)) if ctype != "double" else repr(float(x)) for x in flat) or "0"
    dims = "".join(f"[{max(1, d)}]" for d in np.shape(a))
    return f"static const {ctype} {name}{dims or '[1]'} = {{{body}}};"


def _tableau() -> dict[str, np.ndarray]:
    """RO_* from rodas.py, the one place the RODAS4 coefficients are written."""
    head = _TABLEAU.read_text().split("# --- template begins ---", 1)[1].split("@jit", 1)[0]
    ns = {"np": np}
    exec(compile(head, str(_TABLEAU), "exec"), ns)   # noqa: S102 - our own constant table
    return {k: v for k, v in ns.items() if k.startswith("RO_")}


# what the integrator reads of the generated module's structure (sparsity.structure_source)
STRUCTURE = ("JAC_BASE_IDX", "JAC_GATE_INDEX", "JAC_GATE_ON", "JAC_GATE_PTR", "JAC_GATE_IDX",
             "PERM", "LU_PTR", "LU_COL", "LU_DIAG", "M_SRC")
_CTYPE = {"int64": "long", "bool": "unsigned char", "float64": "double"}


def _arrays(source: str) -> dict[str, np.ndarray]:
    """The generated module's structure arrays (numbers only: written by the compiler)."""
    out = {}
    for node in ast.parse(source).body:
        if isinstance(node, ast.Assign) and isinstance(node.targets[0], ast.Name) and node.targets[0].id in STRUCTURE:
            out[node.targets[0].id] = eval(compile(ast.Expression(node.value), "<structure>", "eval"), {"np": np})  # noqa: S307
    return out


def c_source(source: str, n_states: int, n_rec: int) -> str:
    """The whole C text of one circuit's simulation library: the structure and tableau arrays,
    the circuit's kernels and rhs, the integrator (both translated), and the glue (rodas.c)."""
    arrays = {**_arrays(source), **_tableau()}
    arrays.pop("RO_GAMMA")   # a scalar: the translated template's constant
    lines = ["#include <math.h>", f"#define NS {n_states}", f"#define NR {max(1, n_rec)}"]
    lines += [_c_array(k, v, _CTYPE[str(np.asarray(v).dtype)]) for k, v in arrays.items()]
    template = _TABLEAU.read_text()
    return "\n".join(lines) + "\n\n" + translate(source, host_inputs=False) + "\n" + \
        translate_integrator(template, source) + "\n" + _TEMPLATE.read_text()


def _translated(source: str, n_states: int, n_rec: int) -> str:
    from . import SYNTAX
    with SYNTAX:     # the translator reads syntax trees (compile/__init__.py)
        return c_source(source, n_states, n_rec)


def build(text, cc: str, stem: str = "hydro_c", key: str | None = None) -> Path:
    """Compile C text into a shared library, or find it in the cache; its path. `text` may be a
    callable that makes the text, and `key` what names it instead: a cached library then costs no
    translation at all."""
    digest = hashlib.sha256(((key if key is not None else text) + " ".join([cc, *FLAGS])).encode()).hexdigest()[:16]
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    lib = folder / f"{stem}_{digest}.so"
    if lib.exists():
        return lib
    src = folder / f"{stem}_{digest}.{os.getpid()}.c"
    tmp = folder / f"{stem}_{digest}.{os.getpid()}.so.tmp"
    src.write_text(text() if callable(text) else text)
    try:
        r = subprocess.run([cc, *FLAGS, str(src), "-o", str(tmp), "-lm"], capture_output=True, text=True)
        if r.returncode != 0:
            raise HydroError(f"the C compiler ({cc}) failed on generated code: {r.stderr.strip()[:400]}")
        os.replace(tmp, lib)
    finally:
        src.unlink(missing_ok=True)
        tmp.unlink(missing_ok=True)
    return lib


def _ptr(a: np.ndarray):
    if a.dtype != np.float64 or not a.flags.c_contiguous:
        raise ValueError("the C solver takes C-contiguous float64 arrays")
    return a.ctypes.data_as(_D)


class CModule:
    """The numba module's calls (integrate, observe, rhs, deriv, and their batch forms) on the C
    library, so that simulate.py and its callers need not know which one runs."""

    __name__ = "hydro_c"

    def __init__(self, path: Path, n_states: int, n_rec: int):
        self.path, self.N_STATES, self.N_REC = path, n_states, max(1, n_rec)
        lib = ctypes.CDLL(str(path))
        self._integrate = lib.hydro_integrate
        self._integrate.restype = _L
        self._integrate.argtypes = [_D, _D, _D, _L, _D, _L, _F, _D, _D, _F, _L, _D, _D, _D]
        self._observe = lib.hydro_observe
        self._observe.restype = None
        self._observe.argtypes = [_D, _L, _D, _D, _D, _L, _D]
        self._rhs = lib.hydro_rhs
        self._rhs.argtypes = [_F, _D, _D, _D, _L, _D, _D]
        self._deriv = lib.hydro_deriv
        self._deriv.argtypes = [_F, _D, _D, _D, _L, _D]
        self._integrate_lane = lib.hydro_integrate_lane
        self._integrate_lane.restype = None
        self._integrate_lane.argtypes = [_L, _L, _L, _D, _D, _L, _D, _L, _D, _L, _F, _D, _D, _F, _L, _D, _D, _D, _D]
        self._observe_cols_lane = lib.hydro_observe_cols_lane
        self._observe_cols_lane.restype = None
        self._observe_cols_lane.argtypes = [_L, _L, _L, _D, _L, _D, _D, _L, _D, _L, _D, _L, _D, _L]

    def integrate(self, y0, th, tab, t_out, rtol, atol, typ, h_max, max_steps, y_out, stats, y_last) -> int:
        y0, th, tab, t_out = (np.ascontiguousarray(a, float) for a in (y0, th, tab, t_out))
        atol, typ = np.ascontiguousarray(atol, float), np.ascontiguousarray(typ, float)
        return int(self._integrate(_ptr(y0), _ptr(th), _ptr(tab), tab.shape[1], _ptr(t_out), t_out.size,
                                   float(rtol), _ptr(atol), _ptr(typ), float(h_max), int(max_steps),
                                   _ptr(y_out), _ptr(stats), _ptr(y_last)))

    def observe(self, t_out, y_out, th, tab, rec_out) -> None:
        t_out, th, tab = (np.ascontiguousarray(a, float) for a in (t_out, th, tab))
        self._observe(_ptr(t_out), t_out.size, _ptr(np.ascontiguousarray(y_out, float)), _ptr(th), _ptr(tab),
                      tab.shape[1], _ptr(rec_out))

    def rhs(self, t, y, th, tab, dy, rec) -> None:
        y, th, tab = (np.ascontiguousarray(a, float) for a in (y, th, tab))
        self._rhs(float(t), _ptr(y), _ptr(th), _ptr(tab), tab.shape[1], _ptr(dy), _ptr(rec))

    def deriv(self, t, y, th, tab, dy) -> None:
        y, th, tab = (np.ascontiguousarray(a, float) for a in (y, th, tab))
        self._deriv(float(t), _ptr(y), _ptr(th), _ptr(tab), tab.shape[1], _ptr(dy))

    def integrate_batch(self, y0s, ths, tab, t_out, rtol, atol, typ, h_max, max_steps, y_outs, stats, y_lasts,
                        status, lanes) -> None:
        """Every theta on `lanes` threads, lane k taking runs k, k + lanes, ... in one C call (as
        the numba module's prange); ctypes lets go of the GIL during each. The output arrays must
        be C-contiguous float64 (simulate.py makes them so); `status` is written in place."""
        y0s, ths, tab, t_out, atol, typ = (np.ascontiguousarray(a, float) for a in (y0s, ths, tab, t_out, atol, typ))
        for a in (y_outs, stats, y_lasts):
            _ptr(a)   # refuses an array the C code could not write in place
        codes = np.zeros(len(ths))
        map_threads(lambda k: self._integrate_lane(
            k, lanes, len(ths), _ptr(y0s), _ptr(ths), ths.shape[1], _ptr(tab), tab.shape[1], _ptr(t_out), t_out.size,
            float(rtol), _ptr(atol), _ptr(typ), float(h_max), int(max_steps), _ptr(y_outs), _ptr(stats),
            _ptr(y_lasts), _ptr(codes)), range(lanes), lanes)
        status[:] = codes

    def observe_cols_batch(self, t_out, y_outs, ths, tab, cols, outs, lanes, only_outputs=False) -> None:
        """Only the records `cols` (indices as floats) of every run, into outs (runs, times, cols);
        only_outputs: cols are all declared outputs' (the generated `outputs` computes just those)."""
        t_out, y_outs, ths, tab, cols = (np.ascontiguousarray(a, float) for a in (t_out, y_outs, ths, tab, cols))
        _ptr(outs)
        map_threads(lambda k: self._observe_cols_lane(
            k, lanes, len(ths), _ptr(t_out), t_out.size, _ptr(y_outs), _ptr(ths), ths.shape[1], _ptr(tab),
            tab.shape[1], _ptr(cols), cols.size, _ptr(outs), int(only_outputs)), range(lanes), lanes)


_POOLS: dict = {}
# a forked child has the pools but not their threads: it starts its own (a library user's fork)
os.register_at_fork(after_in_child=_POOLS.clear)


def map_threads(fn, items, workers: int, pool: str = "batch") -> list:
    """fn over items on up to `workers` threads, results in order (C calls let go of the GIL).

    The threads are kept between calls, one set per `pool` name: starting them anew cost 0.25 ms
    a simulation where a seal simulation takes 0.2 ms. Work that waits on another pool's work
    (a candidate fit on its simulations) names its own pool, so the two never wait on each other.
    """
    items = list(items)
    workers = min(len(items), workers)
    if workers <= 1:
        return [fn(x) for x in items]
    key = (pool, workers)
    if key not in _POOLS:
        from concurrent.futures import ThreadPoolExecutor
        _POOLS[key] = ThreadPoolExecutor(max_workers=workers, thread_name_prefix=f"hydro-{pool}")
    return list(_POOLS[key].map(fn, items))


def load(source, n_states: int, n_rec: int, key: str | None = None) -> CModule | None:
    """The C module of a generated source (its text, or a function that makes it, with `key` the
    text that names it: CompiledModel.source_key), or None where there is no compiler or the
    source holds something the translator refuses (the numba module then runs)."""
    cc = compiler()
    if cc is None:
        return None
    text = source if callable(source) else (lambda: source)
    try:
        # named by what makes the C text: the generated source (the sparse structure is in it),
        # both solver files, the translator and this file
        here = Path(__file__)
        name = "\n".join([text() if key is None else key, str(n_states), str(n_rec), _TEMPLATE.read_text(),
                         _TABLEAU.read_text(), *(here.with_name(f).read_text() for f in ("ctranslate.py", "sparsity.py")),
                         here.read_text()])
        lib = build(lambda: _translated(text(), n_states, n_rec), cc, key=name)
        return CModule(lib, n_states, n_rec)
    except Refused as exc:           # said once, with the reason: the run is slower, never silently
        _say_once(f"the C fast path is not taken ({exc}); numba runs this circuit")
        return None


_SAID: set[str] = set()


def _say_once(text: str) -> None:
    if text not in _SAID:
        _SAID.add(text)
        import warnings
        warnings.warn(HydroWarning(text), stacklevel=3)
