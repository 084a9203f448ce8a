"""The Jacobian's structure, read from the generated straight-line rhs, and a column colouring.

Why: a forward-difference Jacobian costs one rhs call per column. Columns that touch disjoint rows
can be perturbed in one call (Curtis, Powell & Reid 1974), so the crane's 9 states + t need fewer
calls. The pattern is structural (which names each line reads), never sampled, so it is never too
sparse: a kernel call is taken to depend on all of its arguments. Dependencies that exist only
while an effect is switched on (or off) are kept apart, so a dormant effect costs no colour.
"""
from __future__ import annotations

import ast
import os

import numpy as np


class Unknown(Exception):
    """An expression whose dependencies cannot be told: the pattern falls back to dense."""


def jacobian_pattern(body_lines: list[str], n: int, switches: frozenset[int] = frozenset()):
    """(base, gates): base[i, j] says dy[i] may depend on y[j] (j < n) or on t (j == n) whatever the
    effect switches; each gate (k, on, extra) adds the entries that exist only when switch th[k]
    is on (on=True) or off. A product with th[k] or (1.0 - th[k]) is what gates a dependency, as
    the line's end pressure is gated by its resistance switch."""
    deps: dict[str, set] = {"t": {(n, frozenset())}}
    rows: list[tuple[int, set]] = []
    try:
        for stmt in ast.parse("\n".join(line.strip() for line in body_lines)).body:
            _assign(stmt, deps, rows, n, switches)
    except Unknown:
        return _dense(n), []
    base, gates = np.zeros((n, n + 1), dtype=bool), {}
    for i, used in rows:
        for col, cond in used:
            if not cond:
                base[i, col] = True
            elif len(cond) == 1:
                k, on = next(iter(cond))
                gates.setdefault((k, on), np.zeros((n, n + 1), dtype=bool))[i, col] = True
            else:
                base[i, col] = True    # two switches at once: kept unconditional (never too sparse)
    return base, [(k, on, pat & ~base) for (k, on), pat in sorted(gates.items())]


def runtime_pattern(base, gates, theta) -> np.ndarray:
    """The pattern for the switches as theta sets them."""
    out = base.copy()
    for k, on, extra in gates:
        if (theta[k] > 0.5) == on:
            out |= extra
    return out


def _assign(stmt, deps, rows, n, switches):
    if not isinstance(stmt, ast.Assign) or len(stmt.targets) != 1:
        raise Unknown
    used, target = _reads(stmt.value, deps, n, switches), stmt.targets[0]
    if isinstance(target, ast.Name):
        deps[target.id] = used
    elif isinstance(target, ast.Tuple) and all(isinstance(x, ast.Name) for x in target.elts):
        for x in target.elts:
            deps[x.id] = used
    elif isinstance(target, ast.Subscript) and isinstance(target.value, ast.Name) and target.value.id == "dy":
        rows.append((_const_index(target), used))
    elif not (isinstance(target, ast.Subscript) and isinstance(target.value, ast.Name) and target.value.id == "rec"):
        raise Unknown


def _reads(node, deps, n, switches) -> set:
    """{(column, condition)}: what an expression reads, each under the switches that gate it."""
    if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name) and node.value.id == "y":
        i = _const_index(node)
        if i is None:
            raise Unknown
        return {(i, frozenset())}
    if isinstance(node, ast.Name):
        if node.id == "y":
            raise Unknown
        return deps.get(node.id, set())
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Mult):
        for gate, other in ((node.left, node.right), (node.right, node.left)):
            lit = _gate(gate, switches)
            if lit is not None:
                return {(c, cond | {lit}) for c, cond in _reads(other, deps, n, switches)
                        if (lit[0], not lit[1]) not in cond}
    out: set = set()
    for child in ast.iter_child_nodes(node):
        if not (isinstance(node, ast.Call) and child is node.func):
            out |= _reads(child, deps, n, switches)
    return out


def _gate(node, switches):
    """(k, True) for th[k], (k, False) for (1.0 - th[k]), with k an effect switch; else None."""
    if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name) and node.value.id == "th":
        k = _const_index(node)
        return (k, True) if k in switches else None
    if (isinstance(node, ast.BinOp) and isinstance(node.op, ast.Sub) and isinstance(node.left, ast.Constant)
            and node.left.value == 1.0):
        lit = _gate(node.right, switches)
        return (lit[0], False) if lit and lit[1] else None
    return None


def _const_index(sub: ast.Subscript) -> int | None:
    return sub.slice.value if isinstance(sub.slice, ast.Constant) and isinstance(sub.slice.value, int) else None


def _dense(n: int) -> np.ndarray:
    return np.ones((n, n + 1), dtype=bool)


def lu_structure(base, extras) -> dict[str, np.ndarray]:
    """lu_structure_of (below), kept on disk by the pattern it is found for: a circuit compiled
    again (every run whose C library is cached already) then needs no scipy.sparse (0.14 s of
    importing, most of a warm run's compile). A file that cannot be read is found again."""
    import hashlib
    import zipfile
    from ..cache import cache_dir
    full = _union(base, extras)
    key = hashlib.sha256(np.packbits(full).tobytes() + str(full.shape).encode()).hexdigest()[:32]
    path = cache_dir() / "lu" / f"{key}.npz"
    try:
        with np.load(path) as z:
            return {k: z[k] for k in ("PERM", "LU_PTR", "LU_COL", "LU_DIAG", "M_SRC")}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        pass
    out = lu_structure_of(base, extras)
    try:                                   # written whole or not at all (two runs at once, a kill)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.stem}.{os.getpid()}.tmp.npz")
        np.savez(tmp, **out)
        os.replace(tmp, path)
    except OSError:
        pass
    return out


def _union(base, extras) -> np.ndarray:
    """The state columns of every switch's pattern together."""
    n = base.shape[0]
    full = base[:, :n].copy()
    for extra in extras:
        full |= extra[:, :n]
    return full


def lu_structure_of(base, extras) -> dict[str, np.ndarray]:
    """The structure of M = I/(h γ) - J for the integrator's sparse L U (solve/rodas.py): an
    order that keeps the fill small, and the fill itself, found once at compile time.

    The pattern is the union of every switch's (the structure must hold whatever theta sets), with
    the diagonal. The order is scipy's reverse Cuthill-McKee on its symmetric part (a kept library:
    a hose's chain stays a band, ten cranes stay ten blocks); the fill is the symbolic elimination
    in that order, without pivoting (a step falls back to the dense inverse on a small pivot).
    Returns PERM (position -> state), LU_PTR, LU_COL (row-wise, sorted), LU_DIAG and M_SRC (the
    dense index of J each entry comes from, -1 for fill)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import reverse_cuthill_mckee
    n = base.shape[0]
    full = _union(base, extras) | np.eye(n, dtype=bool)
    perm = np.asarray(reverse_cuthill_mckee(csr_matrix(full | full.T), symmetric_mode=True), dtype=np.int64)
    where = np.empty(n, dtype=np.int64)
    where[perm] = np.arange(n)
    rows = [set(where[np.nonzero(full[perm[i]])[0]].tolist()) for i in range(n)]
    upper: list[list[int]] = []
    for i in range(n):            # row i gains the upper part of every row k it eliminates with,
        row, k = rows[i], -1      # the fill that brings in as well (found anew after each k)
        while True:
            lower = [c for c in row if k < c < i]
            if not lower:
                break
            k = min(lower)
            row.update(upper[k])
        upper.append(sorted(c for c in row if c > i))
    ptr, col, diag, src = [0], [], [], []
    for i in range(n):
        cols = sorted(rows[i])
        diag.append(ptr[-1] + cols.index(i))
        col += cols
        src += [int(perm[i] * n + perm[j]) if full[perm[i], perm[j]] else -1 for j in cols]
        ptr.append(len(col))
    return {"PERM": perm, "LU_PTR": np.array(ptr, np.int64), "LU_COL": np.array(col, np.int64),
            "LU_DIAG": np.array(diag, np.int64), "M_SRC": np.array(src, np.int64)}


# Up to this many states the iteration matrix's L U is written out as straight-line code (below):
# the crane's 10 states factorise in 48 entries, where the dense inverse touches 200 (the cycle
# 18.1 -> 15.5 ms, bench/bench_crane.py), and a 200-segment line's step costs half the indexed
# sparse L U's (bench/bench_scale.py --crossover). Chosen 256: above it the code grows with the fill
# (gcc -O3 takes seconds more), and the integrator's indexed sparse L U (SPARSE_MIN) takes over.
STRAIGHT_LU_MAX = 256
PIVOT_MIN = 1e-10   # a pivot below this times the largest entry of its row: fall back (rodas.py)
# Above this many states the integrator factorises its iteration matrix sparse on index arrays
# (solve/rodas.py's sparse_lu, in every backend); below it the straight-line code does the same
# faster (bench_scale --crossover).
SPARSE_MIN = STRAIGHT_LU_MAX


def _ints(name: str, a) -> str:
    return f"{name} = np.array({np.asarray(a, dtype=np.int64).ravel().tolist()}, dtype=np.int64)"


def structure_source(base, gates) -> str:
    """Python text of what the integrator reads of the structure (solve/rodas.py): the pattern as
    flat indices (JAC_BASE_IDX, and per effect switch JAC_GATE_INDEX/ON with its entries
    JAC_GATE_IDX[JAC_GATE_PTR[g]..JAC_GATE_PTR[g+1])), and above SPARSE_MIN states the sparse
    L U's structure (lu_structure); below it SPARSE = 0 and one-entry placeholders, so that the
    integrator's text is the same for every circuit."""
    n = base.shape[0]
    extras = [np.asarray(g[2], bool) for g in gates]
    idx = [np.flatnonzero(e) for e in extras]
    lines = [f"JAC_BASE_NNZ = {int(np.count_nonzero(base))}", _ints("JAC_BASE_IDX", np.flatnonzero(base)),
             f"JAC_N_GATES = {len(gates)}", _ints("JAC_GATE_INDEX", [g[0] for g in gates]),
             f"JAC_GATE_ON = np.array({[bool(g[1]) for g in gates]}, dtype=np.bool_)",
             _ints("JAC_GATE_PTR", np.cumsum([0] + [i.size for i in idx])),
             _ints("JAC_GATE_IDX", np.concatenate(idx) if idx else []),
             f"PIVOT_MIN = {PIVOT_MIN!r}"]
    if n <= SPARSE_MIN:
        return "\n".join(lines + ["SPARSE = 0", "LU_NNZ = 1"] + [_ints(k, [0]) for k in
                                                              ("PERM", "LU_PTR", "LU_COL", "LU_DIAG", "M_SRC")])
    s = lu_structure(np.asarray(base, bool), extras)
    return "\n".join(lines + ["SPARSE = 1", f"LU_NNZ = {s['LU_COL'].size}"] +
                     [_ints(k, s[k]) for k in ("PERM", "LU_PTR", "LU_COL", "LU_DIAG", "M_SRC")])


def lu_kernels(base, extras) -> str:
    """Python text of `lu_factor(jac, g, lu, dinv)` and `lu_solve(lu, dinv, b, x)`: the L U of
    M = I·g - J (J flat, row-major) on lu_structure's order and fill, one statement per entry.

    The generated module holds them, so numba compiles them and ctranslate.py makes their C
    (csolver.py): both backends run one text, bit for bit. The pivots are taken in the
    structure's order, without a search; one that is not above PIVOT_MIN times the largest entry
    of its row, or not finite, makes lu_factor return 0.0, and the step falls back to the dense
    inverse with partial pivoting: a hard matrix costs time, never accuracy. lu_solve multiplies by
    the pivots' inverses (dinv), so a step's six solves divide nothing.
    Above STRAIGHT_LU_MAX states both are stubs returning 0.0."""
    n = base.shape[0]
    if n > STRAIGHT_LU_MAX or n == 0:
        return ("GEN_LU_NNZ = 1\n\n@jit\ndef lu_factor(jac: np.ndarray, g, lu: np.ndarray, dinv: np.ndarray):\n"
                "    return 0.0\n\n"
                "@jit\ndef lu_solve(lu: np.ndarray, dinv: np.ndarray, b: np.ndarray, x: np.ndarray):\n    return 0.0\n")
    s = lu_structure(base, extras)
    perm, ptr, col, diag, src = (s[k].tolist() for k in ("PERM", "LU_PTR", "LU_COL", "LU_DIAG", "M_SRC"))
    at = {(i, col[q]): q for i in range(n) for q in range(ptr[i], ptr[i + 1])}
    f = ["@jit", "def lu_factor(jac: np.ndarray, g, lu: np.ndarray, dinv: np.ndarray):",
         f'    """M = I g - J as L U, row by row in the order {perm} (sparsity.lu_kernels)."""']
    for i in range(n):
        row = range(ptr[i], ptr[i + 1])
        for q in row:
            m = f"-jac[{src[q]}]" if src[q] >= 0 else "0.0"
            f.append(f"    lu[{q}] = " + ((f"g - jac[{src[q]}]" if src[q] >= 0 else "g") if q == diag[i] else m))
        f.append(f"    big = abs(lu[{ptr[i]}])")
        for q in row[1:]:
            f += [f"    a = abs(lu[{q}])", "    if a > big:", "        big = a"]
        for q in range(ptr[i], diag[i]):     # eliminate with each earlier row k this row reaches
            k = col[q]
            f.append(f"    lu[{q}] = lu[{q}] * dinv[{k}]")
            f += [f"    lu[{at[i, col[r]]}] = lu[{at[i, col[r]]}] - lu[{q}] * lu[{r}]"
                  for r in range(diag[k] + 1, ptr[k + 1])]
        f += [f"    piv = lu[{diag[i]}]",
              f"    if not (abs(piv) > {PIVOT_MIN!r} * big) or not (abs(piv) < 1e300):",
              "        return 0.0",
              f"    dinv[{i}] = 1.0 / piv"]
    f += ["    return 1.0", ""]
    z = [f"z{i}" for i in range(n)]
    v = ["@jit", "def lu_solve(lu: np.ndarray, dinv: np.ndarray, b: np.ndarray, x: np.ndarray):", '    """x = M⁻¹ b from lu_factor\'s L U."""']
    for i in range(n):
        v.append(f"    {z[i]} = b[{perm[i]}]" + "".join(f" - lu[{q}] * {z[col[q]]}" for q in range(ptr[i], diag[i])))
    for i in reversed(range(n)):
        v.append(f"    {z[i]} = ({z[i]}" + "".join(f" - lu[{q}] * {z[col[q]]}" for q in range(diag[i] + 1, ptr[i + 1]))
                 + f") * dinv[{i}]")
    v += [f"    x[{perm[i]}] = {z[i]}" for i in range(n)] + ["    return 0.0", ""]
    return f"GEN_LU_NNZ = {max(1, len(col))}\n\n" + "\n".join(f + v)
