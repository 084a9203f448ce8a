"""The library calls behind each command: load, compile, run, write. The CLI only formats."""
from __future__ import annotations

import numpy as np

from .read.circuit import load_circuit
from .errors import HydroError
from .jsonio import write_json
from .loading import load_model  # noqa: F401  (the API's first call; its own module, see loading.py)
from .solve.simulate import default_t_end, simulate, solver_options


def run_simulation(path, sets, t_end, out_dir, compiled=True, progress=None, fmt="csv", output_rate=None,
                   check_convergence=False, figures=True) -> dict:
    from .analyses.metrics import check_windows, evaluate, read_metrics
    from .results.files import FORMATS, write_results
    from .analyses.validity import read_ratings, validity_warnings

    model, values = load_model(path, sets)
    metrics = read_metrics(model)
    if fmt not in FORMATS:
        raise HydroError(f"--format must be one of {', '.join(FORMATS)}, got '{fmt}'")
    explicit = t_end is not None
    t_end = default_t_end(model) if t_end is None else t_end
    if not 0 < t_end <= 1e5:
        raise HydroError(f"--t-end must be a positive time in seconds up to 1e5, got {t_end:g}")
    metrics = check_windows(metrics, t_end, explicit)
    read_ratings(model)   # a bad rating is an error before the run, not after it
    from .read.solver_section import check_output_rate
    check_output_rate(output_rate)
    options = solver_options(model, compiled=compiled, output_rate=output_rate)
    sol = simulate(model, t_end, values, options=options,
                   progress=(lambda t: progress(t, t_end)) if progress else None)
    out = out_dir(model.spec.name)
    results = out / f"results.{fmt}"
    write_results(sol, results, fmt)
    summary = {"circuit": model.spec.name, "t_end": t_end, "results": str(results),
               "parameters": {n: v for n, v in values.items()}, "solver": sol.stats}
    found = evaluate(sol, metrics)
    summary.update(found)
    summary["metrics"] = {n: {"value": v, "unit": metrics[n].reported_unit, "kind": metrics[n].kind,
                              "signal": metrics[n].signal, "doc": metrics[n].doc} for n, v in found.items()}
    table = {(metrics[n].doc or n): (v, metrics[n].reported_unit) for n, v in found.items()}
    table["solver wall time"] = (sol.stats["wall_s"], "s")
    table["compile or cache load (first call)"] = (sol.stats["load_s"], "s")
    table["rhs evaluations"] = (sol.stats["rhs_evals"], "")
    summary["warnings"] = validity_warnings(sol)
    if check_convergence:
        from .analyses.convergence import convergence_check
        summary["convergence"] = convergence_check(model, values, t_end, options, metrics, found)
        summary["warnings"] += summary["convergence"]["warnings"]
    summary["figures"] = []
    if figures:   # matplotlib only where a figure is drawn (its import is 0.45 s of CPU)
        from .results.plots import simulation_figures
        summary["figures"] = [str(f) for f in simulation_figures(sol, out, model.spec.name)]
    audit = _energy(sol, out, model.spec.name, figures)
    if audit is not None:
        summary["energy"] = audit
        summary["figures"] += [str(out / "energy.png")] if figures else []
    write_json(out / "summary.json", summary)
    return {"circuit": model.spec.name, "summary": summary, "table": table, "out": str(out),
            "figures": summary["figures"], "warnings": summary["warnings"], "solution": sol}


def _energy(sol, out, title, figure: bool = True) -> dict | None:
    """The energy audit (analyses/energy.py) into energy.csv, energy.png and summary.json's
    `energy`: per phase the supplied energy, the balance and each component's in, out and loss."""
    import csv
    from .analyses.energy import energy_audit, energy_rows
    audit = energy_audit(sol)
    if not audit["supplied_J"]:
        return None   # nothing supplies power (a bench driven by data): no audit to show
    tmp = out / "energy.csv.tmp"
    with tmp.open("w", newline="") as fh:
        csv.writer(fh).writerows(energy_rows(audit))
    tmp.replace(out / "energy.csv")
    if figure:
        from .results.plots import energy_figure
        energy_figure(audit, out / "energy.png", title)
    return {"supplied_J": audit["supplied_J"], "balance": audit["balance"], "csv": str(out / "energy.csv"),
            "phases": {ph: {"supplied_J": row["supplied_J"], "stored_J": row["stored_J"], "balance_J": row["balance_J"],
                            "components": {n: {k: c[k] for k in ("role", "in_J", "out_J", "net_J", "loss_J", "share")}
                                           for n, c in row["components"].items()}}
                       for ph, row in audit["phases"].items()}}


MARGIN = ("margin = declared / required − 1: a minimum (D_p, D_r, crack pressure, bandwidth) passes at ≥ 0, "
          "a maximum (ψ) at ≤ 0, a value (Cv, K_v) within ±2 %")


def run_sizing(path, out_dir) -> dict:
    from .results.plots import natural_frequency_figure
    from .analyses.sizing import size_circuit
    from .units import fmt, si_unit

    spec = load_circuit(path)
    results, notes, figures, missing = size_circuit(spec)
    out = out_dir(spec.name)
    table, warnings = {}, []
    for name, r in results.items():
        row = r.as_json(si_unit(r.quantity))
        row["declared_display"] = fmt(r.declared, r.quantity) if r.declared is not None else "-"
        row["margin"] = f"{(r.declared / r.value - 1) * 100:+.1f} %" if r.declared is not None and r.value else ""
        table[name] = row
        if row["ok"] is False:   # as_json made it a bool (a numpy bool is never `is False`)
            warnings.append(f"{name}: required {row['display']}, declared {row['declared_display']} ({r.equation})")
    drawn = [natural_frequency_figure(figures["natural_frequency"], out)] if "curves" in figures.get("natural_frequency", {}) else []
    payload = {"results": {k: {x: v[x] for x in ("value", "unit", "display", "equation", "declared", "ok", "kind")}
                           for k, v in table.items()}, "notes": notes, "warnings": warnings,
               "not_applied": missing, "margin": MARGIN, "failed": [k for k, v in table.items() if v["ok"] is False]}
    write_json(out / "sizing.json", payload)
    return {"circuit": spec.name, "results": table, "notes": notes, "warnings": warnings, "missing": missing,
            "figures": [str(f) for f in drawn], "figure": str(drawn[0]) if drawn else None, "payload": payload}


def run_linearization(path, sets, at, out_dir, param=None, output=None, grid=False) -> dict:
    """`hydro linearize`: the modes at a time of a simulation from rest, and a Bode plot from a
    parameter to a declared output if both are named. Writes linearize.json (and bode.png)."""
    from .analyses.linearize import frequency_response, linearize
    from .results.plots import bode_figure
    model, values = load_model(path, sets)
    lin = linearize(model, values, at)
    out = out_dir(model.spec.name)
    modes, t_end = lin.modes(), default_t_end(model)
    for m in modes:   # e-folding over 10 times the cycle: a drift within it, not an oscillation or a runaway
        m["drift"] = not m["zero"] and m["natural_frequency"] < 0.1 / t_end
    payload = {"circuit": model.spec.name, "at": at, "parameters": values, "modes": modes,
               "states": lin.states}
    if (param is None) != (output is None):
        raise HydroError("a frequency response needs both --input (a parameter) and --output (a declared output)")
    if param is not None:
        lam = np.array([m["natural_frequency"] for m in payload["modes"] if not m["zero"]])
        # from a decade below the slowest mode to one above the fastest; only zero modes (a pure
        # integrator): 0.01 ... 1000 rad/s (chosen), where a machine's dynamics lie
        w = np.logspace(np.log10(lam.min() / 10), np.log10(lam.max() * 10), 400) if lam.size else np.logspace(-2, 3, 400)
        g = frequency_response(lin, param, output, w)
        payload["frequency_response"] = {"input": param, "output": output, "omega": w.tolist(),
                                         "magnitude": np.abs(g).tolist(), "phase_deg": np.degrees(np.unwrap(
                                             np.angle(g))).tolist()}
        if np.any(np.abs(g) > 0):
            payload["figures"] = [str(bode_figure(w, g, param, output, out / "bode.png"))]
        else:   # in dB a flat line at -6000: no plot, and the reason
            import warnings
            from .errors import HydroWarning
            warnings.warn(HydroWarning(f"the response from {param} to {output} is zero at this state ({output} does "
                                       f"not depend on {param} here): no Bode plot"))
    if grid:
        payload["damping_map"] = _damping_map(model, values, at, out)
        payload.setdefault("figures", []).append(str(out / "damping_map.png"))
    write_json(out / "linearize.json", payload)
    payload["out"] = str(out)
    return payload


def run_robustness(path, sets, samples, out_dir, *, workers=None, scheduler=None, resume=False,
                   progress=None) -> dict:
    """`hydro robustness`: the declared tolerances drawn by quasi-Monte Carlo, each sample simulated
    and logged as it finishes, then the probability of leaving each limit and the sensitivities."""
    from .analyses.metrics import read_metrics
    from .analyses.optimize.evaluate import DaskBackend, Evaluator, LocalBackend
    from .analyses.robustness import draw, read_robustness_spec, summarise
    if not 1 <= samples <= MAX_SAMPLES:
        raise HydroError(f"--samples must be 1 ... {MAX_SAMPLES} (2^20: a million simulations is a study of days "
                         f"on one machine), got {samples}")
    model, values = load_model(path, sets)
    metrics = read_metrics(model)
    rspec = held_by_sets(model, read_robustness_spec(model, metrics), sets)
    draws = draw(rspec, samples)
    out = out_dir(model.spec.name)
    backend = DaskBackend(scheduler, path, sets) if scheduler else LocalBackend(model, workers)
    names = tuple(t.name for t in rspec.tolerances)
    ev = Evaluator(model, values, names, None, out / "evaluations.csv", resume=resume, backend=backend,
                   progress=progress)
    try:
        results = []
        for a in range(0, samples, 64):   # in blocks, so that an interruption loses one block at most
            results += ev.metrics([(d, None) for d in draws[a:a + 64]])
    finally:
        ev.close()
    units = {n: m.reported_unit for n, m in metrics.items()}
    payload = {"circuit": model.spec.name, "parameters": values, "seed": rspec.seed,
               **summarise(rspec, draws, results, units), "simulations": ev.simulated,
               "evaluations_csv": str(out / "evaluations.csv")}
    write_json(out / "robustness.json", payload)
    return payload


MAX_SAMPLES = 2 ** 20


def held_by_sets(model, rspec, sets: dict):
    """A parameter that --set fixes is held at that value, not drawn: its tolerance is dropped, and
    said (drawn anyway, the samples would ignore the --set and the report would show it)."""
    import dataclasses
    import warnings
    from .errors import HydroWarning
    lay = model.layout
    fixed = {q for name in sets for q in lay.targets(name)}
    kept = []
    for t in rspec.tolerances:
        if fixed & set(lay.targets(t.name)):
            warnings.warn(HydroWarning(f"--set holds '{t.name}' at its value: its {t.distribution} tolerance "
                                       "is not drawn"))
        else:
            kept.append(t)
    if not kept:
        raise HydroError("--set holds every parameter that has a tolerance: nothing is left to draw",
                         model.spec.source.where(("robustness", "tolerances")))
    return dataclasses.replace(rspec, tolerances=tuple(kept))


def _damping_map(model, values, at, out) -> dict:
    """The least damping ratio at the operating point over the first two optimize: variables."""
    from .analyses.linearize import damping_map
    from .analyses.metrics import read_metrics
    from .analyses.optimize.problem import read_optimize_spec
    from .results.plots import damping_map_figure
    ospec = read_optimize_spec(model.spec, read_metrics(model))
    axes = {v.name: np.array(v.values) if v.values else np.linspace(v.lo, v.hi, 16) for v in ospec.variables[:2]}
    dm = damping_map(model, values, at, axes)
    damping_map_figure(dm, out / "damping_map.png")
    return dm


def run_export(path, sets, fmu_path, fmi_type: str = "both") -> dict:
    """`hydro export --fmu`: the circuit, at the given parameter values, as an FMU with the
    interfaces fmi_type names (me, cs or both)."""
    from pathlib import Path

    from .results.fmu import export_fmu
    kinds = {"me": ("me",), "cs": ("cs",), "both": ("me", "cs")}
    if fmi_type not in kinds:
        raise HydroError(f"--fmi-type is me, cs or both, got '{fmi_type}'")
    model, values = load_model(path, sets)
    fmu_path = Path(fmu_path)
    if fmu_path.suffix != ".fmu":
        raise HydroError(f"--fmu names a .fmu file, got '{fmu_path}'")
    if not fmu_path.parent.is_dir():   # a typo in the folder makes no folders
        raise HydroError(f"--fmu: the folder '{fmu_path.parent}' does not exist", str(fmu_path))
    return export_fmu(model, values, fmu_path, interfaces=kinds[fmi_type])
