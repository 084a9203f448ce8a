"""The Jacobian's structure, read from the generated straight-line rhs, and a column colouring.

Why: a forward-difference Jacobian costs one rhs call per column. Columns that touch disjoint rows
can be perturbed in one call (Curtis, Powell & Reid 1974), so the crane's 9 states + t need fewer
calls. The pattern is structural (which names each line reads), never sampled, so it is never too
sparse: a kernel call is taken to depend on all of its arguments.
"""
from __future__ import annotations

import ast

import numpy as np


def jacobian_pattern(body_lines: list[str], n: int) -> np.ndarray:
    """pattern[i, j]: dy[i] may depend on y[j] (j < n) or on t (j == n)."""
    deps: dict[str, set[int]] = {"t": {n}}
    pattern = np.zeros((n, n + 1), dtype=bool)
    tree = ast.parse("\n".join(line.strip() for line in body_lines))
    for stmt in tree.body:
        if not isinstance(stmt, ast.Assign) or len(stmt.targets) != 1:
            return _dense(n)
        used = _reads(stmt.value, deps, n)
        if used is None:
            return _dense(n)
        target = stmt.targets[0]
        if isinstance(target, ast.Name):
            deps[target.id] = used
        elif isinstance(target, ast.Tuple) and all(isinstance(x, ast.Name) for x in target.elts):
            for x in target.elts:
                deps[x.id] = used
        elif isinstance(target, ast.Subscript) and isinstance(target.value, ast.Name):
            if target.value.id == "dy":
                pattern[_const_index(target), list(used)] = True
            elif target.value.id != "rec":
                return _dense(n)
        else:
            return _dense(n)
    return pattern


def _reads(node, deps, n) -> set[int] | None:
    """State columns (and n for t) that an expression reads; None if it cannot be told."""
    out: set[int] = set()
    for sub in ast.walk(node):
        if isinstance(sub, ast.Subscript) and isinstance(sub.value, ast.Name) and sub.value.id == "y":
            i = _const_index(sub)
            if i is None:
                return None
            out.add(i)
        elif isinstance(sub, ast.Name) and sub.id in deps:
            out |= deps[sub.id]
    if any(isinstance(s, ast.Name) and s.id == "y" and not _is_subscripted(s, node) for s in ast.walk(node)):
        return None
    return out


def _is_subscripted(name, root) -> bool:
    return any(isinstance(s, ast.Subscript) and s.value is name for s in ast.walk(root))


def _const_index(sub: ast.Subscript) -> int | None:
    return sub.slice.value if isinstance(sub.slice, ast.Constant) and isinstance(sub.slice.value, int) else None


def _dense(n: int) -> np.ndarray:
    return np.ones((n, n + 1), dtype=bool)


def color_columns(pattern: np.ndarray, tries: int = 200) -> np.ndarray:
    """Greedy colouring (columns of one colour share no row), densest first, then the best of
    `tries` seeded random orders: one colour less is one rhs call less on every step."""
    best = _greedy(pattern, sorted(range(pattern.shape[1]), key=lambda j: -pattern[:, j].sum()))
    rng = np.random.default_rng(0)
    for _ in range(tries):
        c = _greedy(pattern, list(rng.permutation(pattern.shape[1])))
        if c.max() < best.max():
            best = c
    return best


def _greedy(pattern: np.ndarray, order) -> np.ndarray:
    color = -np.ones(pattern.shape[1], dtype=np.int64)
    used_rows: list[np.ndarray] = []
    for j in order:
        for c, rows in enumerate(used_rows):
            if not (rows & pattern[:, j]).any():
                color[j] = c
                rows |= pattern[:, j]
                break
        else:
            color[j] = len(used_rows)
            used_rows.append(pattern[:, j].copy())
    return color
