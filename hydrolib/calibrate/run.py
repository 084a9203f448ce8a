"""`hydro compare` and `hydro calibrate` as library calls: they return the JSON payload."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import HydroError
from ..units import display_unit
from .compare import error_summary, predict
from .data import load_experiments
from .figures import overlay_figure, ranking_figure
from .fit import noise_level
from .residual import analyse
from .select import EffectSelection
from .spec import read_calibration_spec
from .writer import calibrated_circuit


def run_compare(path, data_files, sets, out_dir) -> dict:
    from ..api import load_model
    model, _ = load_model(path, sets)
    exps = load_experiments(model, data_files)
    th = model.theta()
    preds = []
    out = Path(out_dir(model.spec.name))
    out.mkdir(parents=True, exist_ok=True)
    figures = []
    for exp in exps:
        pred, _ = predict(model, exp, th)
        if pred is None:
            raise HydroError(f"the simulation driven by {exp.path} failed", model.spec.source.filename)
        preds.append(pred)
        figures.append(str(overlay_figure(model, exp, {"model": pred}, out / f"compare_{exp.name}.png",
                                          f"{model.spec.name} against {Path(exp.path).name}")))
    e = error_summary(model, exps, preds)
    per_file = {exp.name: error_summary(model, [exp], [p]) for exp, p in zip(exps, preds)}
    payload = {**e, "files": per_file, "figures": figures,
               "ignored_columns": {exp.name: exp.ignored for exp in exps if exp.ignored}}
    (out / "compare.json").write_text(json.dumps(payload, indent=2) + "\n")
    return payload


def sigmas(model, exps, declared: dict) -> dict[str, float]:
    """σ per output: declared, else estimated from the data (pooled over files)."""
    out = {}
    for name in {n for e in exps for n in e.outputs}:
        if name in declared:
            out[name] = declared[name]
            continue
        est = [noise_level(e.outputs[name]) for e in exps if name in e.outputs]
        spans = [np.nanmax(e.outputs[name]) - np.nanmin(e.outputs[name]) for e in exps if name in e.outputs]
        out[name] = max(float(np.median(est)), 1e-4 * max(spans), 1e-12)  # a floor: quantised sensors
    return out


def run_calibration(path, data_files, sets, out_dir, fit_options=None, effects="auto", progress=None) -> dict:
    """Fit, select effects, write the calibrated circuit, figures and calibration.json."""
    from ..api import load_model
    model, _ = load_model(path, sets)
    cal = read_calibration_spec(model, fit_options)
    exps = load_experiments(model, data_files)
    sigma = sigmas(model, exps, cal.noise)
    sel = EffectSelection(model, cal.params, model.theta(), sigma, effects=effects, starts=cal.starts,
                          seed=cal.seed, threshold=cal.threshold, progress=progress).fit(exps)
    out = Path(out_dir(model.spec.name))
    out.mkdir(parents=True, exist_ok=True)
    after = sel.after_
    fitted = {p.name: (float(v), p.quantity, float(s)) for p, v, s in zip(after.params, after.values, after.stderr)}
    out_yaml = calibrated_circuit(path, fitted, [(c.component, c.effect) for c in sel.selected_], data_files,
                                  out / f"{model.spec.name}.calibrated.yaml")
    payload = {"circuit": model.spec.name, **_results(model, sel, exps, sigma),
               "calibrated_circuit": str(out_yaml), "paper_estimate": _paper_estimate(model, exps),
               "figures": _figures(model, sel, exps, out, cal.threshold)}
    payload["verdict"] = verdict(sel, payload["error_before"], payload["error_after"])
    (out / "calibration.json").write_text(json.dumps(payload, indent=2) + "\n")
    return payload


def _results(model, sel, exps, sigma) -> dict:
    """The JSON of issue 6: fits, errors E before/after, residual evidence, candidates, selection."""
    before, after = sel.before_, sel.after_
    sols_b = [predict(model, x, sel.theta_before_)[1] for x in exps]
    sols_a = [predict(model, x, sel.theta_after_)[1] for x in exps]
    return {
        "fit": _fit_json(after), "fit_before": _fit_json(before),
        "noise": {n: _in_unit(model, n, s) for n, s in sigma.items()},
        "error_before": error_summary(model, exps, before.preds),
        "residual_before": analyse(model, before, exps, sols_b),
        "candidates": [_trial_json(model, t, exps) for t in sel.trials_],
        "selected": [{"component": c.component, "type": c.type, "effect": c.effect,
                      "params": {p.name: _param_json(after, p.name) for p in c.params}} for c in sel.selected_],
        "error_after": error_summary(model, exps, after.preds),
        "residual_after": analyse(model, after, exps, sols_a),
        "bic_before": sel.bic_before_, "n_samples": before.n, "n_effective": sel.n_eff_before_,
    }


def _figures(model, sel, exps, out: Path, threshold) -> list[str]:
    figures = [str(overlay_figure(model, x, {"before": pb, "after": pa}, out / f"calibration_{x.name}.png",
                                  f"{x.name}: declared model fitted (before) and with the selected effects (after)"))
               for x, pb, pa in zip(exps, sel.before_.preds, sel.after_.preds)]
    if sel.trials_:
        figures.append(str(ranking_figure(sel.trials_, out / "candidates.png", threshold)))
    return figures


def _in_unit(model, name, sigma):
    from .compare import signal_unit
    unit, k = signal_unit(model, name)
    return {"value": sigma * k, "unit": unit}


def _param_json(result, name):
    i = [p.name for p in result.params].index(name)
    p = result.params[i]
    unit, k = display_unit(p.quantity)
    return {"value": float(result.values[i] * k), "unit": unit or "-", "stderr": float(result.stderr[i] * k)}


def _fit_json(result) -> dict:
    return {p.name: _param_json(result, p.name) for p in result.params}


def _trial_json(model, t, exps) -> dict:
    c = t.candidate
    return {"component": c.component, "type": c.type, "effect": c.effect, "round": t.round,
            "params": {p.name: _param_json(t.result, p.name) for p in c.params},
            "total_nrmse": error_summary(model, exps, t.result.preds)["total_nrmse"],
            "bic": t.bic, "delta_bic": t.delta_bic, "accepted": t.accepted}


def _paper_estimate(model, exps) -> dict | None:
    """For a CBV bench: the spring stiffness by the paper's eq. 14-16, beside the model-based fit."""
    from .cbv_estimate import spring_stiffness_eq14_16
    est = spring_stiffness_eq14_16(model, exps)
    if est is None:
        return None
    return {"spring_stiffness_eq14_16": {"value": est["value"] / 1e5, "unit": "bar", "samples": est["samples"]}}


def verdict(sel, e_before, e_after) -> str:
    b, a = e_before["total_nrmse"], e_after["total_nrmse"]
    if not sel.selected_:
        return (f"The declared model explains the data (total NRMSE {b:.3g}): no catalogue effect lowers "
                f"the BIC by more than the threshold, so none is added.")
    names = ", ".join(f"{c.component}.{c.effect}" for c in sel.selected_)
    return (f"The declared model leaves a structured residual (total NRMSE {b:.3g}); adding {names} "
            f"lowers it to {a:.3g}.")
