"""Section 5.4 as procedures: O_nom, one optimisation, the load-range search, the grid map."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .complex import Complex
from .evaluate import Evaluator
from .problem import OptimizeSpec, design_error, works

METHODS = {"complex": (0.0, 0.0), "complex-rf": (0.3, 0.3)}   # (randomisation, forgetting)


@dataclass
class Optimum:
    concept: str
    min_load: float
    design: dict
    e: float
    m_max: dict | None
    m_min: dict | None
    works: bool                     # by the stated definition (for dcv: also forced open)
    works_constraints_only: bool    # the implicit constraints alone
    evaluations: int
    converged: bool
    history: list = field(default_factory=list)   # (design, e) in order


def nominal_oscillation(ev: Evaluator, ospec: OptimizeSpec) -> float:
    """O_nom (eq. 32): O of the initial design at the maximum load."""
    m = ev.metrics([(ospec.initial, ospec.max_load)])[0]
    if m is None:
        from ..errors import HydroError
        raise HydroError("the initial design's simulation failed: O_nom (eq. 32) cannot be found")
    return m["oscillation"]


def optimize(ev: Evaluator, concept: str, ospec: OptimizeSpec, min_load: float, o_nom: float,
             method: str = "complex", seed: int | None = None) -> Optimum:
    """One Complex optimisation of e (eq. 34) for the loads (max_load, min_load)."""
    free = ospec.for_concept(concept)
    fixed = {v.name: ospec.initial[v.name] for v in ospec.variables}

    def designs(xs):
        return [{**fixed, **{v.name: float(x) for v, x in zip(free, xi)}} for xi in xs]

    def errors(xs):
        ds = designs(xs)
        ms = ev.metrics([(d, ld) for d in ds for ld in (ospec.max_load, min_load)])
        return [design_error(concept, ms[2 * i], ms[2 * i + 1], o_nom, ospec) for i in range(len(ds))]

    rand, forget = METHODS[method]
    seed = ospec.seed if seed is None else seed
    runs = []
    for k in range(ospec.restarts):   # independent complexes (seed, seed+1, ...): the best one counts
        cx = Complex(bounds=[(v.lo, v.hi) for v in free], discrete=[v.values for v in free],
                     tol=ospec.tolerance, max_evaluations=ospec.max_evaluations, randomization=rand,
                     forgetting=forget, seed=seed + k)
        runs.append(cx.minimize(lambda x: errors([x])[0], f_many=errors))
    res = min(runs, key=lambda r: r.f)
    best = designs([res.x])[0]
    m_max, m_min = ev.metrics([(best, ospec.max_load), (best, min_load)])
    history = [(designs([x])[0], e) for r in runs for x, e in r.history]
    return Optimum(concept, min_load, best, res.f, m_max, m_min, works(concept, m_max, m_min, ospec),
                   works(concept, m_max, m_min, ospec, own_condition=False), len(history),
                   all(r.converged for r in runs), history)


def load_range_search(ev, concept, ospec, o_nom, method="complex", seed=None, stage=None) -> list[Optimum]:
    """Lower the minimum load in steps, optimising at each, until no design works at both loads
    by either definition. Returns every stage's optimum, highest minimum load first."""
    stages, load = [], ospec.max_load - ospec.load_step
    while load > 0.5 * ospec.load_step:
        if stage:
            stage(load)
        opt = optimize(ev, concept, ospec, load, o_nom, method, seed)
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
    min_load: float


def grid_map(ev, concept, ospec, min_load, o_nom, n_continuous: int = 16) -> GridMap:
    """e over the whole design space: discrete variables at each value, continuous on a grid."""
    from .problem import feasible, load_error
    free = ospec.for_concept(concept)
    axes = {v.name: np.array(v.values) if v.values else np.linspace(v.lo, v.hi, n_continuous) for v in free}
    mesh = np.meshgrid(*axes.values(), indexing="ij")
    fixed = {v.name: ospec.initial[v.name] for v in ospec.variables}
    designs = [{**fixed, **{n: float(m.flat[i]) for n, m in zip(axes, mesh)}} for i in range(mesh[0].size)]
    ms = ev.metrics([(d, ld) for d in designs for ld in (ospec.max_load, min_load)])
    mx, mn = ms[0::2], ms[1::2]
    shape = mesh[0].shape
    e_max = np.array([load_error(concept, m, o_nom, ospec) for m in mx]).reshape(shape)
    e_min = np.array([load_error(concept, m, o_nom, ospec) for m in mn]).reshape(shape)
    ok_max = np.array([feasible(m, ospec) for m in mx]).reshape(shape)
    ok_min = np.array([feasible(m, ospec) for m in mn]).reshape(shape)
    return GridMap(axes, 0.5 * e_max + 0.5 * e_min, e_max, e_min, ok_max & ok_min, ok_max, ok_min, min_load)


def rank_in_grid(gm: GridMap, design: dict) -> int:
    """Rank (0 = best) of the grid cell nearest to a design, by e."""
    idx = tuple(int(np.argmin(np.abs(vals - design[n]) / (np.ptp(vals) or 1.0))) for n, vals in gm.axes.items())
    return int((gm.e < gm.e[idx]).sum())
