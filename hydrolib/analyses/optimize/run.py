"""`hydro optimize` as one library call: read the problem, run the concepts, write files, report."""
from __future__ import annotations

from ...jsonio import write_json
from pathlib import Path

from ...errors import HydroError
from .evaluate import DaskBackend, Evaluator, LocalBackend
from .problem import STARTS, conditions, override_variables, read_optimize_spec
from .study import grid_map, load_range, load_range_search, nominal_metrics, optimize, rank_in_grid


def run_optimization(path, sets, concepts, out_dir, *, min_load=None, search=False, grid=False, seed=None, restarts=None, start=None,
                     workers=None, resume=False, method="complex", scheduler=None, progress=None,
                     stage=None, variables=None) -> dict:
    """Optimise each concept; returns the JSON payload (one concept: its own object)."""
    from ...loading import load_model
    model, values = load_model(path, sets)
    ospec = _problem(model, min_load, seed, restarts, variables, start)
    concepts = _concepts(ospec, concepts)
    out = out_dir(model.spec.name)
    backend = DaskBackend(scheduler, path, sets) if scheduler else LocalBackend(model, workers)
    ev = Evaluator(model, values, tuple(v.name for v in ospec.variables), ospec.load, out / "evaluations.csv",
                   resume=resume, backend=backend, progress=progress)
    try:
        nominal = nominal_metrics(ev, ospec)
        results = []
        for concept in concepts:
            say = (lambda text, c=concept: stage(f"{c}: {text}")) if stage else (lambda text: None)
            results.append(_concept(model, values, ev, concept, ospec, nominal, out, search, grid, method, say))
            _write(out, results, nominal, ev)   # after each concept: nothing lost if interrupted
    finally:
        ev.close()
    o_nom = next(iter(nominal.values()), None)
    payload = results[0] if len(results) == 1 else {"concepts": results, "O_nom": o_nom, "nominal": nominal}
    payload["circuit"] = model.spec.name
    payload["variables"] = [v.name for v in ospec.variables]
    payload["variable_units"] = {v.name: _unit_of(model, v.name) for v in ospec.variables}   # best is SI
    payload["table3"] = table3(results)
    payload["simulations"] = ev.simulated
    payload["evaluations_csv"] = str(out / "evaluations.csv")
    write_json(out / "optimize.json", payload)
    (out / "optimize.partial.json").unlink(missing_ok=True)   # the whole result is written: the partial one is not needed
    return payload


def _problem(model, min_load, seed, restarts, variables, start=None):
    """The circuit's optimize: section with the command line's overrides, checked."""
    from ..metrics import read_metrics
    metrics = read_metrics(model)
    ospec = read_optimize_spec(model.spec, metrics, {m.name: m.reported_unit for m in metrics.values()})
    if min_load is not None and ospec.load is None:
        raise HydroError("--min-load needs optimize.load in the circuit (the parameter that carries the load)")
    ospec = ospec.with_(min_load=min_load, seed=seed, restarts=restarts, start=start)
    if ospec.start not in STARTS:
        raise HydroError(f"--start must be one of {', '.join(STARTS)}, got '{ospec.start}'")
    ospec = override_variables(model.spec, ospec, variables)
    if ospec.restarts < 1:
        raise HydroError("--restarts must be at least 1")
    if ospec.seed < 0:
        raise HydroError(f"--seed must be a whole number ≥ 0, got {ospec.seed}")
    if ospec.load and not 0 < ospec.min_load < ospec.max_load:
        raise HydroError(f"--min-load must lie between 0 and the maximum load {_load_text(ospec, ospec.max_load)}")
    return ospec


def _concepts(ospec, asked: list[str] | None) -> list[str]:
    """The concepts asked for ('all', or names); the circuit's first by default."""
    declared = list(ospec.concepts)
    asked = asked or [next((c for c in declared if ospec.concepts[c].default), declared[0])]
    out = [c for item in asked for c in (declared if item == "all" else [item])]
    for c in out:
        if c not in ospec.concepts:
            raise HydroError(f"unknown concept '{c}' (the circuit declares {', '.join(declared)}; or all)")
    return list(dict.fromkeys(out))


def _load_text(ospec, load) -> str:
    if load is None:
        return "as declared"
    unit, k = ospec.load_unit
    return f"{load / k:.0f} {unit}"


def _concept(model, values, ev, concept, ospec, nominal, out, search, grid, method, say) -> dict:
    """One concept: optimise (or search the load range), then its figures and JSON entry."""
    from .figures import convergence_figure, grid_figure
    if search:
        stages = load_range_search(ev, concept, ospec, nominal, method,
                                   stage=lambda ld: say(f"min load {_load_text(ospec, ld)}"))
    else:
        say(f"min load {_load_text(ospec, ospec.min_load)}")
        stages = [optimize(ev, concept, ospec, ospec.min_load, nominal, method)]
    (lo, hi), chosen = load_range(stages, ospec)
    (lo_c, _), _ = load_range(stages, ospec, own_condition=False)
    best = chosen or stages[0]
    entry = _entry(model, concept, best, stages, ospec, nominal, (lo, hi), lo_c)
    figures = [convergence_figure(stages, out / f"convergence_{_slug(concept)}.png", ospec)]
    if grid:
        say("grid map")
        gm = grid_map(ev, concept, ospec, best.min_load, nominal)
        entry["grid"] = {"cells": int(gm.e.size), "best_cell_e": float(gm.e.min()),
                         "cells_better_than_optimum": int((gm.e < best.e).sum()),
                         "rank_of_nearest_cell": rank_in_grid(gm, best.design)}
        figures.append(grid_figure(model, gm, best.design, concept, ospec, out / f"grid_{_slug(concept)}.png"))
    figures.append(_optimum_figure(model, values, ospec, best, out))
    entry["figures"] = [str(f) for f in figures]
    return entry


def works_means(ospec, concept) -> str:
    what = "the declared constraints" + (" at both loads" if ospec.load else "")
    own = [b.doc or b.text(ospec.units.get(b.metric, "")) for b in ospec.concepts[concept].works]
    return what + "".join(f", and {o} ({b.name})" for o, b in zip(own, ospec.concepts[concept].works))


def _entry(model, concept, best, stages, ospec, nominal, rng, lo_constraints) -> dict:
    lo, hi = rng
    k = ospec.load_unit[1]

    def kg(x):   # the load in its display unit (kg for a mass: x / 1.0, exactly x)
        return None if x is None else x / k
    return {
        "concept": concept, "description": ospec.concepts[concept].doc, "method_seed": ospec.seed,
        "start": ospec.start,
        "best": {**best.design, "objective": best.e, "min_load_kg": kg(best.min_load),
                 "works": best.works, "converged": best.converged},
        "load": ospec.load, "load_unit": ospec.load_unit[0] or None,
        "load_range": {"min_kg": kg(lo), "max_kg": kg(hi)},
        "load_range_constraints_only": {"min_kg": kg(lo_constraints), "max_kg": kg(hi)},
        "works_means": works_means(ospec, concept),
        "conditions": conditions(concept, best.ms, ospec),
        "O_nom": next(iter(nominal.values()), None), "nominal": nominal,
        "metric_units": dict(ospec.units),
        "at_max_load": best.m_max, "at_min_load": best.m_min,
        "evaluations": sum(s.evaluations for s in stages),
        "converged": best.converged,
        "stages": [{"min_load_kg": kg(s.min_load), **s.design, "objective": s.e, "works": s.works,
                    "works_constraints_only": s.works_constraints_only, "evaluations": s.evaluations,
                    "converged": s.converged}
                   for s in stages],
    }


def table3(results: list[dict]) -> list[dict]:
    """The paper's Table 3 with numbers: each concept's design, objective, its metrics at the
    maximum load (and relative to the nominal design), its own conditions, and the load range."""
    rows = []
    for r in results:
        mx = r["at_max_load"]
        design = {k: v for k, v in r["best"].items() if k not in ("objective", "min_load_kg", "works", "converged")}
        rows.append({"concept": r["concept"], **design, "objective": r["best"]["objective"],
                     "at_max_load": mx,
                     "over_nominal": {n: (mx[n] / v if mx else None) for n, v in r["nominal"].items()},
                     **r["conditions"],
                     "load_range_kg": [r["load_range"]["min_kg"], r["load_range"]["max_kg"]]})
    return rows


def _optimum_figure(model, values, ospec, best, out: Path) -> Path:
    from ...solve.simulate import simulate
    from .figures import optimum_figure
    sols, labels = [], []
    for load in ospec.cases(best.min_load):
        case = {} if load is None else {ospec.load: load}
        sols.append(simulate(model, values={**values, **best.design, **case}))
        labels.append(_load_text(ospec, load) + (f" ({load / ospec.max_load:.0%} load)" if load else ""))
    d = ", ".join(f"{k} = {v:.4g}" for k, v in best.design.items())
    return optimum_figure(sols, labels, f"concept {best.concept}: optimum {d}",
                          out / f"optimum_{_slug(best.concept)}.png")


def _slug(concept: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in concept)


def _write(out: Path, results, nominal, ev):
    write_json(out / "optimize.partial.json", {"concepts": results, "nominal": nominal, "simulations": ev.simulated})


def _unit_of(model, name: str) -> dict:
    """A design variable's display unit and its factor (display = factor · SI): cm³/rev, bar."""
    from ...units import display_unit
    unit, factor = display_unit(model.spec.parameters[name].quantity)
    return {"unit": unit, "factor": factor}
