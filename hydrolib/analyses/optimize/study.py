"""Section 5.4 as procedures: O_nom, one optimisation, the load-range search, the grid map."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .complex import Complex, ComplexResult
from .evaluate import Evaluator
from .problem import OptimizeSpec, design_error, works

METHODS = {"complex": (0.0, 0.0), "complex-rf": (0.3, 0.3)}   # (randomisation, forgetting)


@dataclass
class Optimum:
    concept: str
    min_load: float | None
    design: dict
    e: float
    ms: list                        # metrics at each operating case (max load first)
    works: bool                     # by the stated definition (with the concept's own conditions)
    works_constraints_only: bool    # the declared constraints alone
    evaluations: int
    converged: bool
    history: list = field(default_factory=list)   # (design, e) in order

    @property
    def m_max(self):
        return self.ms[0]

    @property
    def m_min(self):
        return self.ms[-1]


def nominal_metrics(ev: Evaluator, ospec: OptimizeSpec) -> dict[str, float]:
    """The normalising values of eq. 32 (O_nom): the initial design's metrics at the maximum load."""
    from ...errors import HydroError
    if not ospec.nominal_metrics:
        return {}
    m = ev.metrics([(ospec.initial, ospec.cases(ospec.min_load)[0])])[0]
    if m is None:
        raise HydroError("the initial design's simulation failed: the nominal values (eq. 32) cannot be found")
    for name in ospec.nominal_metrics:
        if not (math.isfinite(m[name]) and m[name] != 0):
            raise HydroError(f"the initial design's '{name}' is {m[name]:g}: it cannot normalise the objective")
    return {name: m[name] for name in ospec.nominal_metrics}


def scan_points(free) -> np.ndarray:
    """A coarse factorial scan of the design space: each discrete variable at up to 7 of its values,
    each continuous one at 1/6, 1/2 and 5/6 of its range (at most 3^4 designs; beyond, 48 of them
    evenly spread by a fixed-seed draw, so that a run stays reproducible)."""
    levels = []
    for v in free:
        if v.values:
            vals = np.asarray(v.values, float)
            levels.append(vals if vals.size <= 7 else vals[np.linspace(0, vals.size - 1, 7).round().astype(int)])
        else:
            levels.append(v.lo + (v.hi - v.lo) * np.array([1 / 6, 1 / 2, 5 / 6]))
    if np.prod([lv.size for lv in levels]) <= 81:
        return np.array(np.meshgrid(*levels, indexing="ij")).reshape(len(levels), -1).T
    rng = np.random.default_rng(12345)
    return np.array([[rng.choice(lv) for lv in levels] for _ in range(48)])


def refine_from_scan(free, errors, cx_args, seed, combos=2, budget=None):
    """The default search: a coarse scan, then a Complex over the continuous variables at each of the
    `combos` best settings of the discrete ones (a Complex that moves a discrete variable settles on
    one value early: on the crane, ψ = 1.5 to 4 differ by a few thousandths of e along the Cv_BT
    valley). Each Complex starts from its setting's scanned points, best first (already simulated, so
    free), topped up with random points (Box's spread). Returns the runs and the scan's (x, e).

    `budget`: the most designs evaluated in all (max_evaluations): the scan takes at most half of it
    (evenly thinned), each Complex an even share of what is left, its free start points not counted."""
    budget = budget or cx_args["max_evaluations"]
    pts = scan_points(free)
    if len(pts) > max(1, budget // 2):
        pts = pts[np.linspace(0, len(pts) - 1, max(1, budget // 2)).round().astype(int)]
    left = budget - len(pts)
    es = errors(list(pts))
    scanned = list(zip(pts, es))
    disc = [i for i, v in enumerate(free) if v.values]
    cont = [i for i, v in enumerate(free) if not v.values]
    order = np.argsort(es, kind="stable")
    settings = list(dict.fromkeys(tuple(pts[i][disc]) for i in order))[:combos]
    runs, rng = [], np.random.default_rng(seed)
    if not cont:
        return runs, scanned
    lo, hi = np.array([free[i].lo for i in cont]), np.array([free[i].hi for i in cont])
    for j, setting in enumerate(settings):
        mine = [pts[i][cont] for i in order if tuple(pts[i][disc]) == setting]

        def full(xc, setting=setting):
            x = np.empty(len(free))
            x[disc], x[cont] = setting, xc
            return x

        def part(xs, full=full):
            return errors([full(x) for x in xs])

        k = max(2 * len(cont), 3)
        x0 = (mine + [lo + rng.random(lo.size) * (hi - lo) for _ in range(k)])[:k]
        free_starts = min(len(mine), k)
        share = left // (len(settings) - j)
        cx = Complex(bounds=list(zip(lo, hi)), seed=seed + j, **{**cx_args, "max_evaluations": share + free_starts})
        r = cx.minimize(lambda x: part([x])[0], x0=x0, f_many=part)
        left -= max(0, len(r.history) - free_starts)
        r.x, r.history = full(r.x), [(full(x), e) for x, e in r.history]
        runs.append(r)
    return runs, scanned


def optimize(ev: Evaluator, concept: str, ospec: OptimizeSpec, min_load: float | None, nominal: dict,
             method: str = "complex", seed: int | None = None) -> Optimum:
    """One Complex optimisation of e (eq. 34) over the operating cases (max_load, min_load).

    start "scan" (the default) begins from the best design of a coarse scan; "random" is the
    paper's random initial complex."""
    free = ospec.for_concept(concept)
    fixed = {v.name: ospec.initial[v.name] for v in ospec.variables}
    cases = ospec.cases(min_load)

    def designs(xs):
        return [{**fixed, **{v.name: float(x) for v, x in zip(free, xi)}} for xi in xs]

    def errors(xs):
        ds = designs(xs)
        ms = ev.metrics([(d, ld) for d in ds for ld in cases])
        k = len(cases)
        return [design_error(concept, ms[k * i:k * i + k], nominal, ospec) for i in range(len(ds))]

    rand, forget = METHODS[method]
    seed = ospec.seed if seed is None else seed
    # a point outside the variables' ranges costs what a broken constraint does (it was 1 whatever
    # the problem's penalty: with a penalty of 10 such a point looked better than every design)
    cx_args = dict(tol=ospec.tolerance, max_evaluations=ospec.max_evaluations, randomization=rand,
                   forgetting=forget, penalty=ospec.penalty, graded=ospec.infeasible == "graded")
    runs, scanned = [], []
    # max_evaluations bounds the designs of the whole optimisation, shared evenly by its searches
    left, searches = ospec.max_evaluations, ospec.restarts
    if ospec.start == "scan":
        runs, scanned = refine_from_scan(free, errors, cx_args, seed, budget=left // searches)
        left -= len(scanned) + sum(len(r.history) for r in runs) - _free_starts(runs, scanned)
        searches -= 1
    # independent random complexes (seed, seed+1, ...), the paper's way; with a scan, restarts beyond it
    for k in range(searches):
        cx = Complex(bounds=[(v.lo, v.hi) for v in free], discrete=[v.values for v in free], seed=seed + k,
                     **{**cx_args, "max_evaluations": max(1, left // (searches - k))})
        runs.append(cx.minimize(lambda x: errors([x])[0], f_many=errors))
        left -= len(runs[-1].history)
    # the best design evaluated: Complex-RF's forgetting may age the best point out of its complex
    candidates = [(r.x, r.f) for r in runs] + [xe for r in runs for xe in r.history] + scanned
    x_best, f_best = min(candidates, key=lambda xe: xe[1])
    res = ComplexResult(x_best, f_best, 0, all(r.converged for r in runs), [])
    best = designs([res.x])[0]
    ms = ev.metrics([(best, ld) for ld in cases])
    history = [(designs([x])[0], e) for x, e in scanned] + \
        [(designs([x])[0], e) for r in runs for x, e in r.history]
    simulated = len({tuple(sorted(d.items())) for d, _ in history})   # designs run, repeats cached
    return Optimum(concept, min_load, best, res.f, ms, works(concept, ms, ospec),
                   works(concept, ms, ospec, own_condition=False), simulated,
                   all(r.converged for r in runs), history)


def _free_starts(runs, scanned) -> int:
    """The start points of the scan's Complexes that the scan had already evaluated."""
    seen = {tuple(np.round(x, 12)) for x, _ in scanned}
    return sum(1 for r in runs for x, _ in r.history if tuple(np.round(x, 12)) in seen)


def load_range_search(ev, concept, ospec, nominal, method="complex", seed=None, stage=None) -> list[Optimum]:
    """Lower the minimum load in steps, optimising at each, until no design works at both loads
    by either definition. Returns every stage's optimum, highest minimum load first."""
    from ...errors import HydroError
    if not (ospec.load and ospec.load_step):
        raise HydroError("--search-load-range needs optimize.load and optimize.load_step in the circuit")
    stages, load = [], ospec.max_load - ospec.load_step
    while load > 0.5 * ospec.load_step:
        if stage:
            stage(load)
        opt = optimize(ev, concept, ospec, load, nominal, method, seed)
        stages.append(opt)
        if not (opt.works or opt.works_constraints_only):
            break
        load -= ospec.load_step
    return stages


def load_range(stages: list[Optimum], ospec: OptimizeSpec, own_condition: bool = True):
    """(min_kg, max_kg) of the lowest stage that worked without a failing stage above it."""
    low = None
    for s in stages:
        if not (s.works if own_condition else s.works_constraints_only):
            break
        low = s
    return (low.min_load if low else None, ospec.max_load), low


@dataclass
class GridMap:
    axes: dict                       # variable name -> grid values
    e: np.ndarray                    # eq. 34 over the grid
    e_max: np.ndarray                # the error at the maximum load alone
    e_min: np.ndarray
    feasible: np.ndarray             # works at both loads (constraints only)
    ok_max: np.ndarray               # the constraints hold at the maximum load
    ok_min: np.ndarray
    min_load: float | None


def grid_map(ev, concept, ospec, min_load, nominal, n_continuous: int = 16) -> GridMap:
    """e over the whole design space: discrete variables at each value, continuous on a grid."""
    from .problem import feasible, load_error
    free = ospec.for_concept(concept)
    axes = {v.name: np.array(v.values) if v.values else np.linspace(v.lo, v.hi, n_continuous) for v in free}
    mesh = np.meshgrid(*axes.values(), indexing="ij")
    fixed = {v.name: ospec.initial[v.name] for v in ospec.variables}
    designs = [{**fixed, **{n: float(m.flat[i]) for n, m in zip(axes, mesh)}} for i in range(mesh[0].size)]
    cases = ospec.cases(min_load)
    ms = ev.metrics([(d, ld) for d in designs for ld in cases])
    mx, mn = ms[0::len(cases)], ms[len(cases) - 1::len(cases)]
    shape = mesh[0].shape
    e_max = np.array([load_error(concept, m, nominal, ospec) for m in mx]).reshape(shape)
    e_min = np.array([load_error(concept, m, nominal, ospec) for m in mn]).reshape(shape)
    ok_max = np.array([feasible(m, ospec) for m in mx]).reshape(shape)
    ok_min = np.array([feasible(m, ospec) for m in mn]).reshape(shape)
    e = e_max if len(cases) == 1 else 0.5 * e_max + 0.5 * e_min
    return GridMap(axes, e, e_max, e_min, ok_max & ok_min, ok_max, ok_min, min_load)


def rank_in_grid(gm: GridMap, design: dict) -> int:
    """Rank (0 = best) of the grid cell nearest to a design, by e."""
    idx = tuple(int(np.argmin(np.abs(vals - design[n]) / (np.ptp(vals) or 1.0))) for n, vals in gm.axes.items())
    return int((gm.e < gm.e[idx]).sum())
