"""Box's Complex method (Box 1965), as the paper's section 5.4 uses it, with Complex-RF.

Configuration in the constructor, work in `minimize`, results with a trailing underscore.
Explicit bounds are handled as the paper does: a point outside them costs e = 1 (the caller's
objective is evaluated only inside). Discrete variables are evaluated at the nearest allowed value.
Complex-RF (Krus & Andersson) adds a random term to the retraction toward the centroid and a
forgetting factor that ages old function values, so a complex does not collapse on a plateau.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np


@dataclass
class ComplexResult:
    x: np.ndarray
    f: float
    evaluations: int
    converged: bool
    history: list[tuple[np.ndarray, float]] = field(default_factory=list)


@dataclass
class Complex:
    bounds: Sequence[tuple[float, float]]
    discrete: Sequence[Sequence[float] | None] | None = None   # allowed values per variable, or None
    alpha: float = 1.3            # reflection coefficient (Box)
    tol: float = 1e-4             # stop when best and worst agree within this (absolute on f)
    max_evaluations: int = 300
    size: int | None = None       # points in the complex; 2n as in the paper, at least 3
    randomization: float = 0.0    # Complex-RF: random term in the retraction (0 = classic Box)
    forgetting: float = 0.0       # Complex-RF: ageing of old function values (0 = none)
    penalty: float = 1.0          # e outside the explicit bounds (the paper's e = 1)
    graded: bool = False          # and more the further outside (relative to each range): a direction back
    seed: int = 0

    def snap(self, x: np.ndarray) -> np.ndarray:
        """The point that is evaluated: discrete variables at their nearest allowed value."""
        x = np.array(x, float)
        for i, allowed in enumerate(self.discrete or []):
            if allowed is not None:
                a = np.asarray(allowed, float)
                x[i] = a[np.argmin(np.abs(a - x[i]))]
        return x

    def _inside(self, x) -> bool:
        return all(lo <= xi <= hi for xi, (lo, hi) in zip(x, self.bounds))

    def _outside(self, x) -> float:
        """What a point outside the explicit bounds costs: the penalty, graded by how far outside."""
        if not self.graded:
            return self.penalty
        return self.penalty + sum(max(lo - xi, xi - hi, 0.0) / (hi - lo) for xi, (lo, hi) in zip(x, self.bounds))

    def minimize(self, f: Callable[[np.ndarray], float], x0: Sequence[Sequence[float]] | None = None,
                 f_many: Callable[[list[np.ndarray]], list[float]] | None = None) -> ComplexResult:
        """Minimise f; f_many, if given, evaluates several points in one call (in parallel): the
        starting complex, and each reflection together with the retraction that would follow it
        (speculative: used only where the reflection fails, so the path is f's alone)."""
        rng = np.random.default_rng(self.seed)
        lo, hi = (np.array(v, float) for v in zip(*self.bounds))
        # 2n (the paper); at least 3, since with n = 1 two points collapse onto the better one
        # (the centroid of the others is that point, and every retraction moves toward it)
        k = self.size or max(2 * len(lo), 3)
        history: list[tuple[np.ndarray, float]] = []
        ahead: dict[bytes, float] = {}      # values of points evaluated ahead of their turn

        def value(x):
            xs = self.snap(x)
            key = xs.tobytes()
            val = ahead.pop(key) if key in ahead else float(f(xs)) if self._inside(xs) else self._outside(xs)
            history.append((xs, val))
            return val

        def many(xs) -> list[float]:
            snapped = [self.snap(p) for p in xs]
            inside = [s for s in snapped if self._inside(s)]
            got = iter(f_many(inside) if inside else [])
            return [float(next(got)) if self._inside(s) else self._outside(s) for s in snapped]

        def retract(x_new, c, best, gen):
            # halfway toward the centroid; RF also pulls toward the best and adds noise
            eps = self.randomization * (hi - lo) * (gen.random(len(lo)) - 0.5)
            return 0.5 * (x_new + (1 - self.randomization) * c + self.randomization * best) + eps

        def with_next(x, c, best):
            """x's value, with the retraction after it evaluated in the same call (f_many)."""
            a = self.snap(x)
            if f_many is not None and a.tobytes() not in ahead and len(history) + 1 < self.max_evaluations:
                gen = np.random.default_rng()
                gen.bit_generator.state = rng.bit_generator.state   # the draws the retraction would make
                b = self.snap(retract(x, c, best, gen))
                if a.tobytes() != b.tobytes():
                    ahead[a.tobytes()], ahead[b.tobytes()] = many([a, b])
            return value(x)

        pts = np.array(x0, float) if x0 is not None else lo + rng.random((k, len(lo))) * (hi - lo)
        if f_many is not None:
            snapped = [self.snap(p) for p in pts]
            vals = np.array(many(snapped))
            history += list(zip(snapped, vals))
        else:
            vals = np.array([value(p) for p in pts])
        for i in range(k):  # Box: start from feasible points; redraw any that cost the penalty
            for _ in range(50):
                if vals[i] < self.penalty or len(history) >= self.max_evaluations:
                    break
                pts[i] = lo + rng.random(len(lo)) * (hi - lo)
                vals[i] = value(pts[i])
        age = np.zeros(k)
        converged = False
        while len(history) < self.max_evaluations:
            seen = vals + self.forgetting * age * (vals.max() - vals.min())  # RF: old values look worse
            w = int(np.argmax(seen))
            if abs(vals.max() - vals.min()) <= self.tol:
                converged = True
                break
            c = (pts.sum(axis=0) - pts[w]) / (k - 1)
            best = pts[int(np.argmin(vals))]
            x_new = c + self.alpha * (c - pts[w])
            f_new = with_next(x_new, c, best)
            others = np.delete(seen, w)
            tries = 0
            while f_new >= others.max() and len(history) < self.max_evaluations and tries < 30:
                x_new = retract(x_new, c, best, rng)
                f_new = with_next(x_new, c, best)
                tries += 1
            pts[w], vals[w] = x_new, f_new
            age += 1
            age[w] = 0
            ahead.clear()     # a point evaluated ahead and not used: its turn did not come
        b = int(np.argmin(vals))
        return ComplexResult(self.snap(pts[b]), float(vals[b]), len(history), converged, history)
