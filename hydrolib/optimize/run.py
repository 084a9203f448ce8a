"""`hydro optimize` as one library call: read the problem, run the concepts, write files, report."""
from __future__ import annotations

import json
from pathlib import Path

from ..errors import HydroError
from .evaluate import DaskBackend, Evaluator, LocalBackend
from .problem import CONCEPTS, forced_open, override_variables, read_optimize_spec
from .study import grid_map, load_range, load_range_search, nominal_oscillation, optimize, rank_in_grid


def run_optimization(path, sets, concepts, out_dir, *, min_load=None, search=False, grid=False, seed=None, restarts=None,
                     workers=None, resume=False, method="complex", scheduler=None, progress=None,
                     stage=None, variables=None) -> dict:
    """Optimise each concept; returns the JSON payload (one concept: its own object)."""
    from ..api import load_model
    model, values = load_model(path, sets)
    ospec = _problem(model, concepts, min_load, seed, restarts, variables)
    out = out_dir(model.spec.name)
    backend = DaskBackend(scheduler, path, sets) if scheduler else LocalBackend(model, workers)
    ev = Evaluator(model, values, tuple(v.name for v in ospec.variables), ospec.load, out / "evaluations.csv",
                   resume=resume, backend=backend, progress=progress)
    o_nom = nominal_oscillation(ev, ospec)
    results = []
    for concept in concepts:
        say = (lambda text, c=concept: stage(f"{c}: {text}")) if stage else (lambda text: None)
        results.append(_concept(model, values, ev, concept, ospec, o_nom, out, search, grid, method, say))
        _write(out, results, o_nom, ev)   # after each concept: nothing lost if interrupted
    payload = results[0] if len(results) == 1 else {"concepts": results, "O_nom": o_nom}
    payload["circuit"] = model.spec.name
    payload["table3"] = table3(results)
    payload["simulations"] = ev.simulated
    payload["evaluations_csv"] = str(out / "evaluations.csv")
    (out / "optimize.json").write_text(json.dumps(payload, indent=2) + "\n")
    return payload


def _problem(model, concepts, min_load, seed, restarts, variables):
    """The circuit's optimize: section with the command line's overrides, checked."""
    for c in concepts:
        if c not in CONCEPTS:
            raise HydroError(f"unknown concept '{c}' (choose from {', '.join(CONCEPTS)}, or all)")
    ospec = read_optimize_spec(model.spec).with_(min_load=min_load, seed=seed, restarts=restarts)
    ospec = override_variables(model.spec, ospec, variables)
    if ospec.restarts < 1:
        raise HydroError("--restarts must be at least 1")
    if not 0 < ospec.min_load < ospec.max_load:
        raise HydroError(f"--min-load must lie between 0 and the maximum load {ospec.max_load:.0f} kg")
    return ospec


def _concept(model, values, ev, concept, ospec, o_nom, out, search, grid, method, say) -> dict:
    """One concept: optimise (or search the load range), then its figures and JSON entry."""
    from .figures import convergence_figure, grid_figure
    if search:
        stages = load_range_search(ev, concept, ospec, o_nom, method, stage=lambda ld: say(f"min load {ld:.0f} kg"))
    else:
        say(f"min load {ospec.min_load:.0f} kg")
        stages = [optimize(ev, concept, ospec, ospec.min_load, o_nom, method)]
    (lo, hi), chosen = load_range(stages, ospec)
    (lo_c, _), _ = load_range(stages, ospec, own_condition=False)
    best = chosen or stages[0]
    entry = _entry(concept, best, stages, ospec, o_nom, ev, (lo, hi), lo_c)
    figures = [convergence_figure(stages, out / f"convergence_{_slug(concept)}.png")]
    if grid:
        say("grid map")
        gm = grid_map(ev, concept, ospec, best.min_load, o_nom)
        entry["grid"] = {"cells": int(gm.e.size), "best_cell_e": float(gm.e.min()),
                         "cells_better_than_optimum": int((gm.e < best.e).sum()),
                         "rank_of_nearest_cell": rank_in_grid(gm, best.design)}
        figures.append(grid_figure(gm, best.design, concept, ospec.max_load, out / f"grid_{_slug(concept)}.png"))
    figures.append(_optimum_pressures(model, values, ospec, best, out))
    entry["figures"] = [str(f) for f in figures]
    return entry


def _entry(concept, best, stages, ospec, o_nom, ev, rng, lo_constraints) -> dict:
    lo, hi = rng
    return {
        "concept": concept, "description": CONCEPTS[concept], "method_seed": ospec.seed,
        "best": {**best.design, "objective": best.e, "min_load_kg": best.min_load,
                 "works": best.works, "converged": best.converged},
        "load_range": {"min_kg": lo, "max_kg": hi},
        "load_range_constraints_only": {"min_kg": lo_constraints, "max_kg": hi},
        "works_means": ("implicit constraints at both loads and the CBV ≥ "
                        f"{ospec.forced_open:.0%} open at steady lowering" if concept == "dcv"
                        else "implicit constraints at both loads"),
        "O_nom": o_nom, "forced_open": ospec.forced_open,
        "at_max_load": best.m_max, "at_min_load": best.m_min,
        "evaluations": sum(s.evaluations for s in stages),
        "stages": [{"min_load_kg": s.min_load, **s.design, "objective": s.e, "works": s.works,
                    "works_constraints_only": s.works_constraints_only, "evaluations": s.evaluations}
                   for s in stages],
    }


def table3(results: list[dict]) -> list[dict]:
    """The paper's Table 3 with numbers: dynamic performance, reliability, load range."""
    rows = []
    for r in results:
        mx, mn = r["at_max_load"], r["at_min_load"]
        forced = forced_open(mx, mn, r["forced_open"])
        rows.append({"concept": r["concept"], "psi": r["best"].get("psi"), "cv_bt": r["best"].get("cv_bt"),
                     "objective": r["best"]["objective"],
                     "O_max_load": mx["oscillation"] if mx else None,
                     "O_over_O_nom": mx["oscillation"] / r["O_nom"] if mx else None,
                     "cbv_forced_open": forced,   # operational reliability: no active CBV in series
                     "load_range_kg": [r["load_range"]["min_kg"], r["load_range"]["max_kg"]]})
    return rows


def _optimum_pressures(model, values, ospec, best, out: Path) -> Path:
    from ..simulate import simulate
    from .figures import optimum_figure
    sols, labels = [], []
    for load in (ospec.max_load, best.min_load):
        sols.append(simulate(model, values={**values, **best.design, ospec.load: load}))
        labels.append(f"{load:.0f} kg ({load / ospec.max_load:.0%} load)")
    names = {"psi": "ψ", "cv_bt": "Cv_BT"}
    d = ", ".join(f"{names.get(k, k)} = {v:.4g}" for k, v in best.design.items())
    return optimum_figure(sols, labels, f"concept {best.concept}: optimum {d}",
                          out / f"optimum_{_slug(best.concept)}.png")


def _slug(concept: str) -> str:
    return concept.replace("+", "_")


def _write(out: Path, results, o_nom, ev):
    (out / "optimize.partial.json").write_text(json.dumps({"concepts": results, "O_nom": o_nom,
                                                           "simulations": ev.simulated}, indent=2) + "\n")
