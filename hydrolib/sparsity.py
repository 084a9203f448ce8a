"""The Jacobian's structure, read from the generated straight-line rhs, and a column colouring.

Why: a forward-difference Jacobian costs one rhs call per column. Columns that touch disjoint rows
can be perturbed in one call (Curtis, Powell & Reid 1974), so the crane's 9 states + t need fewer
calls. The pattern is structural (which names each line reads), never sampled, so it is never too
sparse: a kernel call is taken to depend on all of its arguments. Dependencies that exist only
while an effect is switched on (or off) are kept apart, so a dormant effect costs no colour.
"""
from __future__ import annotations

import ast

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
    """The structure of M = I/(h γ) - J for the C integrator's sparse L U (solver/rodas.c): an
    order that keeps the fill small, and the fill itself, found once at compile time.

    The pattern is the union of every switch's (the structure must hold whatever theta sets), with
    the diagonal. The order is scipy's reverse Cuthill-McKee on its symmetric part (a kept library:
    a hose's chain stays a band, ten cranes stay ten blocks); the fill is the symbolic elimination
    in that order, without pivoting (the C code falls back to the dense inverse on a small pivot).
    Returns PERM (position -> state), LU_PTR, LU_COL (row-wise, sorted), LU_DIAG and M_SRC (the
    dense index of J each entry comes from, -1 for fill)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import reverse_cuthill_mckee
    n = base.shape[0]
    full = base[:, :n].copy()
    for extra in extras:
        full |= extra[:, :n]
    full |= np.eye(n, dtype=bool)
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
