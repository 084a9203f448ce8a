"""`hydro compare` and `hydro calibrate` as library calls: they return the JSON payload."""
from __future__ import annotations

import time

from pathlib import Path

import numpy as np

from ...component import hook   # bench_estimates(model, experiments): closed-form estimates on bench data
from ...errors import HydroError
from ...jsonio import write_json
from ...units import display_unit
from .compare import error_summary, predict, signal_unit
from .data import load_experiments
from .figures import overlay_figure, ranking_figure, term_figure
from .fit import noise_level
from .inputs import account_for_input_noise, input_noise_json, input_noise_words
from .residual import analyse
from .select import EffectSelection
from .sensor import MIN_REST_ROWS, MIN_REST_S, account_for_sensor_offsets, sensor_words, standstill
from .spec import read_calibration_spec
from .writer import calibrated_circuit


def run_compare(path, data_files, sets, out_dir, output_rate=None) -> dict:
    """The model against measured data. The errors are read at the data's own samples; with
    `output_rate` [Hz] the overlays also draw the model on a uniform grid at that rate (a record
    sampled slower than the dynamics it shows)."""
    from ...loading import load_model
    from ...solve.simulate import simulate
    from .compare import FIT_OPTIONS
    import dataclasses
    model, _ = load_model(path, sets)
    from ...read.solver_section import check_output_rate
    check_output_rate(output_rate)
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
        fine = None if output_rate is None else simulate(
            model, exp.t_end, theta=th, data=exp.inputs, table=exp.table(model),
            options=dataclasses.replace(FIT_OPTIONS, output_rate=output_rate))
        figures.append(str(overlay_figure(model, exp, {"model": pred}, out / f"compare_{exp.name}.png",
                                          f"{model.spec.name} against {Path(exp.path).name}", fine)))
    e = error_summary(model, exps, preds)
    for text in far_from_data(model, exps, preds):
        import warnings
        from ...errors import HydroWarning
        warnings.warn(HydroWarning(text))
    per_file = {exp.name: {**error_summary(model, [exp], [p]), "standstill": _standstill(model, exp, p)}
                for exp, p in zip(exps, preds)}
    payload = {**e, "files": per_file, "figures": figures,
               "ignored_columns": {exp.name: exp.ignored for exp in exps if exp.ignored}}
    write_json(out / "compare.json", payload)
    return payload


def _standstill(model, exp, pred) -> dict:
    """Each signal predicted the second way: with the sensor's offset read where the record starts
    at rest (sensor.standstill), beside the first (the sensor as zeroed: `rms` of the file)."""
    out = {}
    for name, meas in exp.outputs.items():
        got = standstill(exp, pred[name], name)
        unit, k = signal_unit(model, name)
        if got is None:
            out[name] = {"offset": None, "why": f"{exp.name} does not start at rest for {MIN_REST_ROWS} samples "
                                                 f"and {MIN_REST_S:g} s: no offset can be read there"}
            continue
        ok = np.isfinite(meas)
        r = pred[name][ok] + got["value"] - meas[ok]
        out[name] = {"offset": got["value"] * k, "unit": unit, "rows": got["rows"], "seconds": got["seconds"],
                     "rms": float(np.sqrt(np.mean(r ** 2))) * k}
    return out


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


def run_calibration(path, data_files, sets, out_dir, fit_options=None, effects="auto", progress=None, *,
                    workers=None, scheduler=None) -> dict:
    """Fit, select effects, write the calibrated circuit, figures and calibration.json. The
    candidates' refits run on `workers` threads (default: two a core), or as tasks on the Dask
    cluster at `scheduler`."""
    from ...loading import load_model
    from ...solve.simulate import set_workers
    from .jobs import LocalJobs
    if workers is not None and workers < 1:
        raise HydroError(f"--workers must be at least 1, got {workers}")
    model, _ = load_model(path, sets)
    cal = read_calibration_spec(model, fit_options)
    _check_effects(model, effects)
    if not cal.params and effects == "none":
        raise HydroError("nothing to fit: the circuit has no 'calibration: {fit: ...}' and no --fit was given "
                         "(and --effects none adds no effect)", model.spec.source.filename)
    clock = time.perf_counter()
    exps = load_experiments(model, data_files)
    _informative(exps)
    sigma = sigmas(model, exps, cal.noise)
    exps, input_noise = account_for_input_noise(model, exps, sigma)
    _moves_outputs(model, cal.params, exps)
    exps, sensor = account_for_sensor_offsets(model, exps, cal.params, model.theta(), sigma, cal.threshold, cal.seed)
    as_written = [predict(model, x, model.theta())[0] for x in exps]
    far = far_from_data(model, exps, as_written)
    if far:   # a fit would bend the parameters to data of another machine, and call it calibrated
        raise HydroError(f"{far[0]}; nothing is fitted", exps[0].path)
    timings = {"data, noise and sensors": time.perf_counter() - clock}
    set_workers(workers)
    if scheduler:
        from .remote import DaskJobs
        runner = DaskJobs(scheduler, path, sets, data_files)
    else:
        runner = LocalJobs(workers)
    try:
        sel = EffectSelection(model, cal.params, model.theta(), sigma, effects=effects, starts=cal.starts,
                              seed=cal.seed, threshold=cal.threshold, progress=progress, runner=runner).fit(exps)
    finally:
        runner.close()
    timings.update(sel.timings_)
    clock = time.perf_counter()
    out = Path(out_dir(model.spec.name))
    out.mkdir(parents=True, exist_ok=True)
    after = sel.after_
    fitted = {p.name: (float(v), p.quantity, float(s)) for p, v, s in zip(after.params, after.values, after.stderr)}
    alone = {qs[0]: cp for cp, qs in model.layout.bindings.items() if len(qs) == 1}
    out_yaml = calibrated_circuit(path, fitted, [(c.component, c.effect) for c in sel.selected_], data_files,
                                  out / f"{model.spec.name}.calibrated.yaml", alone)
    payload = {"circuit": model.spec.name, **_results(model, sel, exps, sigma),
               "calibrated_circuit": str(out_yaml), "paper_estimate": _paper_estimate(model, exps),
               "figures": _figures(model, sel, exps, out, cal.threshold)}
    payload["hand_fit"] = _hand_fit(model, cal, sel, exps, sigma)
    payload["ignored_columns"] = {exp.name: exp.ignored for exp in exps if exp.ignored}
    payload["input_noise"] = input_noise_json(model, input_noise)
    payload["sensor"] = sensor
    payload["error_as_written"] = error_summary(model, exps, as_written) if all(p is not None for p in as_written) else None
    payload["reaches_noise"] = _reaches_noise(payload["error_after"], payload["noise"])
    payload["inert"] = [f"{c.component}.{c.effect}" for c in sel.inert_]
    payload["verdict"] = verdict(sel, payload["error_before"], payload["error_after"], payload["reaches_noise"],
                                 payload["error_as_written"]) + input_noise_words(payload["input_noise"]) + \
        sensor_words(sensor) + inert_words(payload["inert"])
    timings["figures and files"] = time.perf_counter() - clock
    payload["timings_s"] = {k: round(v, 2) for k, v in timings.items()}   # what each phase took [s]
    write_json(out / "calibration.json", payload)
    return payload


def _results(model, sel, exps, sigma) -> dict:
    """The JSON of issue 6: fits, errors E before/after, residual evidence, candidates, selection."""
    before, after = sel.before_, sel.after_
    sols_b = [predict(model, x, sel.theta_before_)[1] for x in exps]
    sols_a = [predict(sel.model, x, sel.theta_after_)[1] for x in exps]   # with a new term's code
    return {
        "fit": _fit_json(after), "fit_before": _fit_json(before),
        "noise": {n: _in_unit(model, n, s) for n, s in sigma.items()},
        "error_before": error_summary(model, exps, before.preds),
        "residual_before": analyse(model, before, exps, sols_b),
        "candidates": [_trial_json(model, t, exps) for t in sel.trials_],
        "selected": [{"component": c.component, "type": c.type, "effect": c.effect,
                      "params": {p.name: _param_json(after, p.name) for p in c.params},
                      "indistinguishable_from": _rivals(sel, c),
                      "inclusion_probability": _trial_of(sel, c).inclusion}
                     for c in sel.selected_],
        "error_after": error_summary(model, exps, after.preds),
        "residual_after": analyse(model, after, exps, sols_a),
        "bic_before": sel.bic_before_, "n_samples": before.n, "n_effective": sel.n_eff_before_,
        # rounds after which the residual was white at the noise (None: the rounds ended otherwise)
        "white_after_rounds": sel.white_after_,
        "new_term": _term_json(sel),
    }


def _term_json(sel) -> dict | None:
    """The sum of shapes tried when the catalogue ran out (None if the residual was white by then)."""
    t = next((t for t in sel.trials_ if t.sparse), None)
    if t is None:
        return None
    c = t.candidate
    return {"component": c.component, "effect": c.effect, "accepted": t.accepted,
            "terms": {p.name.rsplit(".", 1)[1]: _param_json(t.result, p.name) for p in c.params},
            "delta_bic": t.delta_bic, "at_bound": t.at_bound or None,
            "held_out_rss": None if t.held_out is None else {"without": t.held_out[0], "with": t.held_out[1]},
            "description": describe_term(sel.model, t), "inclusion_probability": t.inclusion,
            "indistinguishable_from": [{"description": describe_term(sel.model, r, shapes_only=True), "bic_above": r.bic - t.bic}
                                       for r in t.rivals]}


def describe_term(model, trial, shapes_only=False) -> str:
    """The term in an engineer's words: which component, which shapes, how large (shapes_only: the
    shapes and sizes alone, for a rival of a term already named)."""
    comp = model.spec.components[trial.candidate.component]
    eff = next(e for e in comp.effects if e.name == trial.candidate.effect)
    docs = {p.name: p.doc for p in eff.params}
    parts = []
    k = len(trial.candidate.params)
    for p, v in zip(trial.result.params[-k:], trial.result.values[-k:]):
        short = p.name.rsplit(".", 1)[1]
        formula, _, words = docs.get(short, short).partition(": ")
        unit, factor = display_unit(p.quantity)
        parts.append(f"{words or short}, {v * factor:+.3g} {unit}·{formula.removeprefix('c·')}")
    if shapes_only:
        return "; ".join(parts)
    return f"{comp.name} {eff.doc.split(':')[0]}, which no catalogue effect describes: " + "; ".join(parts)


def _trial_of(sel, c):
    """The accepted trial that took c (alone, or as one of a pair)."""
    return next(t for t in sel.trials_ if t.accepted and c in (t.candidate, t.partner))


def _rivals(sel, c) -> list[dict]:
    """Other effects that explain these data about as well as c (ΔBIC < RIVAL), and what would tell."""
    trial = _trial_of(sel, c)
    return [{"effect": f"{r.candidate.component}.{r.candidate.effect}", "bic_above": r.bic - trial.bic,
             "experiment": " / ".join(x for x in (c.reveal, r.candidate.reveal) if x) or None,
             **({"description": describe_term(sel.model, r)} if trial.sparse else {})} for r in trial.rivals]


def _figures(model, sel, exps, out: Path, threshold) -> list[str]:
    figures = [str(overlay_figure(model, x, {"before": pb, "after": pa}, out / f"calibration_{x.name}.png",
                                  f"{x.name}: declared model fitted (before) and with the selected effects (after)"))
               for x, pb, pa in zip(exps, sel.before_.preds, sel.after_.preds)]
    if sel.trials_:
        figures.append(str(ranking_figure(sel.trials_, out / "candidates.png", threshold)))
    term = next((t for t in sel.trials_ if t.sparse), None)
    if term is not None:
        figures.append(str(term_figure(sel, term, exps, out / "new_term.png")))
    return figures


def _in_unit(model, name, sigma):
    from .compare import signal_unit
    unit, k = signal_unit(model, name)
    return {"value": sigma * k, "unit": unit}


def _param_json(result, name):
    i = [p.name for p in result.params].index(name)
    p = result.params[i]
    unit, k = display_unit(p.quantity)
    se = float(result.stderr[i] * k)   # inf: the data cannot tell this parameter (singular JᵀJ)
    return {"value": float(result.values[i] * k), "unit": unit or "-", "stderr": se if np.isfinite(se) else None,
            "identifiable": bool(np.isfinite(se))}


def _fit_json(result) -> dict:
    return {p.name: _param_json(result, p.name) for p in result.params}


def _trial_json(model, t, exps) -> dict:
    c = t.candidate
    return {"component": c.component, "type": c.type, "effect": c.effect, "round": t.round,
            "params": {p.name: _param_json(t.result, p.name) for p in c.params + (t.partner.params if t.partner else ())},
            "total_nrmse": error_summary(model, exps, t.result.preds)["total_nrmse"],
            "bic": t.bic, "delta_bic": t.delta_bic, "accepted": t.accepted, "dropped": t.dropped,
            "at_bound": t.at_bound or None,
            "with": None if t.partner is None else f"{t.partner.component}.{t.partner.effect}",
            "held_out_rss": None if t.held_out is None else {"without": t.held_out[0], "with": t.held_out[1]},
            "held_out_records": None if t.held_out_records is None else
            {name: {"without": wo, "with": w} for name, (wo, w) in t.held_out_records.items()},
            # null, as held_out_records, where the records were never put to that check
            "held_out_records_stalled": None if t.held_out_records is None else t.held_out_stalled}


def _paper_estimate(model, exps) -> dict | None:
    """Each component's closed-form estimates on bench data (the CBV's eq. 14-16), beside the fit."""
    found = {name: est for comp in model.spec.components.values()
             for name, est in hook(comp, "bench_estimates", lambda m, e: {})(model, exps).items()}
    return found or None


MIN_SPAN = 0.05   # [s] shorter data cannot show a hydraulic transient (ms) and a mechanism's (0.1 s+)


FAR = 10.0   # (chosen) a model this many times the data's own size away does not describe them


def far_from_data(model, exps, preds) -> list[str]:
    """Sentences for each output where the model as written is over FAR times the measured
    signal's size (its range, or its RMS if larger) from it: data of another circuit whose column
    names happen to match, or a column in another unit than its header says."""
    out = []
    e = error_summary(model, exps, preds)
    for name, s in e["signals"].items():
        meas = np.concatenate([x.outputs[name][np.isfinite(x.outputs[name])] for x in exps if name in x.outputs])
        _, k = display_unit_of(model, name)
        size = k * max(float(np.ptp(meas)), float(np.sqrt(np.mean(meas ** 2))), 1e-300)
        if not s["rms"] <= FAR * size:   # NaN (a failed simulation) is far too
            out.append(f"'{name}': the model as written is {s['rms']:.3g} {s['unit']} RMS from the data, "
                       f"{s['rms'] / size:.3g} times their size ({size:.3g} {s['unit']}): are these data a record of "
                       "this circuit, with each column in the unit its header names?")
    return out


def display_unit_of(model, name):
    from ..metrics import signal_unit
    unit, si_per_unit = signal_unit(model, name)
    return unit, 1.0 / si_per_unit


def _moves_outputs(model, params, exps) -> None:
    """Every fitted parameter moves a compared output somewhere in its range. One that moves none
    (a friction on a rod whose motion the data prescribe: the drive takes its force) leaves the fit
    free to wander it, and makes every standard error unknown; it is refused at its line."""
    from .candidates import probe_points
    from .fit import Residuals
    res = Residuals(model, exps, list(params), model.theta(), {n: 1.0 for e in exps for n in e.outputs})
    ends = [[v for v in (p.lo, p.hi) if np.isfinite(v)] for p in params]
    r = res.batch(probe_points(params))   # one batch: the start, then each parameter at its ends
    at = 1
    for p, vs in zip(params, ends):
        moved = [r[i] for i in range(at, at + len(vs))]
        at += len(vs)
        if all(np.array_equal(r[0], x) for x in moved):
            unit, k = display_unit(p.quantity)
            raise HydroError(f"fit '{p.name}' moves no compared output ({', '.join(sorted(res.masks[0]))}) anywhere "
                             f"from {p.lo * k:g} to {p.hi * k:g} {unit}: nothing can fit it; take it out of the fit",
                             model.spec.source.where(("calibration", "fit", p.name)))


def _informative(exps) -> None:
    """Data a fit can learn from: long enough, and outputs that vary (a constant fits anything)."""
    for e in exps:
        if e.t[-1] - e.t[0] < MIN_SPAN:
            raise HydroError(f"the data span {e.t[-1] - e.t[0]:.3g} s, shorter than a circuit's time constants "
                             f"(at least {MIN_SPAN:g} s to calibrate)", f"{e.path}:{len(e.t) + 1}")
        for name, x in e.outputs.items():
            ok = x[np.isfinite(x)]
            if ok.size and np.ptp(ok) == 0:
                raise HydroError(f"column '{name}' is constant: it carries nothing to fit", f"{e.path}:2")


def _check_effects(model, effects) -> None:
    """--effects names catalogue effects of this circuit (component.effect or effect)."""
    from ...read.circuit import did_you_mean
    from .candidates import candidates, sparse_effects
    if effects in ("auto", "none"):
        return
    known = {f"{c.component}.{c.effect}" for c in candidates(model, model.theta())} | set(sparse_effects(model))
    short = {k.split(".", 1)[1] for k in known}
    for name in effects:
        if name not in known and name not in short:
            raise HydroError(f"--effects {name}: not an effect this circuit can switch on"
                             f"{did_you_mean(name, known | short)} (have: {', '.join(sorted(known)) or 'none'})")


def _reaches_noise(e_after, noise) -> bool:
    """The fit reaches the data: every signal's RMS within twice its noise level σ."""
    return all(s["rms"] <= 2.0 * noise[n]["value"] for n, s in e_after["signals"].items() if n in noise)


def inert_words(names: list[str]) -> str:
    """The candidates not tried because nothing they act on reaches a compared output."""
    if not names:
        return ""
    one = len(names) == 1
    return (f" Not tried: {', '.join(names)} {'moves' if one else 'move'} no compared output on these data, anywhere "
            f"in {'its' if one else 'their'} range (what {'it acts' if one else 'they act'} on is imposed by the data "
            "or never reaches the outputs).")


def verdict(sel, e_before, e_after, reaches_noise=True, as_written=None) -> str:
    b, a = e_before["total_nrmse"], e_after["total_nrmse"]
    written = f" (as written: {as_written['total_nrmse']:.3g})" if as_written else ""
    worst = max(e_after["signals"].items(), key=lambda kv: kv[1]["nrmse"])
    gap = (f" It does not reach the data: {worst[0]} is still {worst[1]['rms']:.3g} {worst[1]['unit']} RMS, more "
           "than twice the noise; the model lacks something the catalogue does not have, or the fit stalled."
           if not reaches_noise else "")
    held = [t for t in sel.trials_ if t.held_out is not None and not t.accepted]
    held_txt = "".join(f" {t.candidate.component}.{t.candidate.effect} lowered the BIC but, refitted on half the "
                       f"time blocks, not the error on the other half ({t.held_out[1]:.4g} against "
                       f"{t.held_out[0]:.4g}): it fits these samples, not the process, and is not added."
                       for t in held if t.held_out[1] >= t.held_out[0])
    held_txt += "".join(_outpredicted(sel, t) for t in held if t.held_out[1] < t.held_out[0] and not _failed_records(t))
    held_txt += "".join(f" {t.candidate.component}.{t.candidate.effect} lowered the BIC and the error on held-out "
                        f"time blocks, but fitted on the other records it does not predict {', '.join(_failed_records(t))} "
                        "better than the model without it: it fits these operating points, not another, and is "
                        "not added." for t in held if _failed_records(t))
    held_txt += _stalled(sel)
    white = sel.white_after_
    if not sel.selected_ and white == 0:
        return (f"The declared model, fitted, leaves total NRMSE {b:.3g}{written} and a residual that is white "
                "noise at the sensor's level in every signal: nothing is left for an effect to explain, so none "
                "is tried. The declared model explains the data.")
    if not sel.selected_:
        head = (f"The declared model, fitted, leaves total NRMSE {b:.3g}{written}; no catalogue effect lowers "
                f"the BIC by more than the threshold and the error on held-out data, so none is added.{held_txt}")
        return head + (gap or " The fit reaches the noise: the declared model explains the data.")
    term = next((t for t in sel.trials_ if t.sparse and t.accepted), None)
    outside = (f" That is {describe_term(sel.model, term)} (a sum of shapes fitted to the residual: "
               f"ΔBIC {term.delta_bic:.0f}, and a lower error on held-out time blocks).") if term else ""
    if term and term.rivals:   # sums the data cannot tell apart: each named, and how to tell them
        outside += "".join(f" On these data it could as well be {describe_term(sel.model, r, shapes_only=True)} "
                           f"(BIC {r.bic - term.bic:+.1f})" for r in term.rivals) + \
            f"; to tell them apart: {term.candidate.reveal or 'vary the conditions'}."
    names = ", ".join(f"{c.component}.{c.effect}" for c in sel.selected_)
    gone = [f"{t.candidate.component}.{t.candidate.effect}" for t in sel.trials_ if t.dropped]
    outside += (" Dropped again once that sum was taken, since beside it they no longer lower the BIC by the "
                f"threshold (each had stood in for part of it): {', '.join(gone)}." if gone and term else "")
    alike = [(t.candidate, r.candidate) for t in sel.trials_ if t.accepted and not t.sparse for r in t.rivals]
    tell = "".join(f" On these data {a.component}.{a.effect} and {b.component}.{b.effect} explain it about "
                   f"equally well; to tell them apart: {' / '.join(x for x in (a.reveal, b.reveal) if x) or 'vary the conditions'}."
                   for a, b in alike)
    done = (" The residual is then white noise at the sensor's level in every signal: no further effect is "
            "tried." if white else "")
    return (f"The declared model, fitted, leaves a structured residual (total NRMSE {b:.3g}{written}); adding "
            f"{names} lowers it to {a:.3g}.{done}{outside}{gap}{tell}{held_txt}")


def _outpredicted(sel, t) -> str:
    """A trial that passed both held-out checks and was not taken: the one of its round that
    predicted the left-out records better was (HeldOutChecks._predicts)."""
    won = next((w for w in sel.trials_ if w.accepted and w.round == t.round and w.held_out_records), None)
    if won is None or not t.held_out_records:
        return ""
    mine, theirs = (sum(w for _, w in x.held_out_records.values()) for x in (t, won))
    return (f" {t.candidate.component}.{t.candidate.effect} also lowered the error on held-out time blocks and "
            f"on the records left out, but {won.candidate.component}.{won.candidate.effect} predicted those "
            f"records better ({theirs:.4g} against {mine:.4g}) and was taken instead.")


def _stalled(sel) -> str:
    """Where the leave-one-record-out checks that decided effects (taken, or refused for a record
    they did not predict) rest on refits that stopped at their evaluation limit: a prediction from
    wherever the fit stopped, so the choice there is weakly determined by the data."""
    weak = [f"{t.candidate.component}.{t.candidate.effect} ({', '.join(t.held_out_stalled)} left out)"
            for t in sel.trials_ if t.held_out_stalled and (t.accepted or _failed_records(t))]
    if not weak:
        return ""
    return (" The checks on the records left out rest in part on refits that stopped at their evaluation limit "
            f"before converging: {'; '.join(weak)}. Those records determine the choice only weakly.")


def _failed_records(t) -> list[str]:
    """The records an effect, fitted on the others, did not predict better than the model without
    it (a rejected effect's: [] where it passed that check or was not put to it)."""
    from .heldout import predicts_records
    if not t.held_out_records or predicts_records(t.held_out_records):
        return []
    return [name for name, (wo, w) in t.held_out_records.items() if w >= wo]


def _hand_fit(model, cal, sel, exps, sigma) -> dict | None:
    """The classical law fitted on the same records (reference.hand_fit), where the selection took
    an effect on a component that has one: what the selected effects bought over it."""
    from .reference import hand_fit
    if not any(hook(model.spec.components[c.component], "classical_law", ()) for c in sel.selected_
               if c.component in model.spec.components):
        return None
    return hand_fit(model, cal.params, model.theta(), exps, sigma, cal.seed)
