"""What is left after a fit: is it white, where does it live, what does it correlate with.

A residual that is only sensor noise is white (no autocorrelation) and spread evenly; one that a
missing effect leaves is autocorrelated, sits in some phases of the run and follows a physical
quantity — the evidence that points to the effect.
"""
from __future__ import annotations

import numpy as np


def lag1(r: np.ndarray) -> float:
    r = r - r.mean()
    d = float(r @ r)
    return float(r[1:] @ r[:-1] / d) if d > 0 and r.size > 2 else 0.0


def n_effective(segments) -> float:
    """Samples worth of independent information: n(1-ρ₁)/(1+ρ₁) per series (an AR(1) reading)."""
    total = 0.0
    for _, _, r in segments:
        rho = min(max(lag1(r), 0.0), 0.999)
        total += max(1.0, r.size * (1 - rho) / (1 + rho))
    return total


def phases(v: np.ndarray) -> dict[str, np.ndarray]:
    """Moving + (extending: lifting the crane), moving − (lowering), at rest, by the rod speed."""
    thr = 0.05 * np.nanmax(np.abs(v)) if np.any(np.isfinite(v)) and np.nanmax(np.abs(v)) > 0 else np.inf
    return {"moving +": v > thr, "moving -": v < -thr, "at rest": np.abs(v) <= thr}


def regressors(model, sol, t: np.ndarray) -> dict[str, np.ndarray]:
    """Physically meaningful quantities at the sample times: speeds, their sign, pressures, their
    drops across each cylinder and valve, and sign(v)·p (what pressure-dependent friction follows)."""
    lay, out = model.layout, {}
    at = lambda name: np.interp(t, sol.t, sol[name])  # noqa: E731
    v = next((at(r) for r in lay.records if r.endswith(".v")), None)
    if v is not None:
        out["v"], out["sign(v)"], out["|v|"] = v, np.sign(v), np.abs(v)
    pressures = [r for r in lay.records if r.endswith(".p")]
    for r in pressures:
        out[r] = at(r)
        if v is not None:
            out[f"sign(v)·{r}"] = np.sign(v) * out[r]
    for a, b in zip(pressures, pressures[1:]):
        out[f"{a} − {b}"] = out[a] - out[b]
    for r in lay.records:
        if r.endswith(".flow"):
            out[r] = at(r)
    return out


def analyse(model, fit_result, experiments, solutions) -> dict:
    """Whiteness, phase and regressor evidence per signal (residuals in units of σ)."""
    pooled: dict[str, dict] = {}
    for k, name, r in fit_result.segments:
        entry = pooled.setdefault(name, {"r": [], "phase": {}, "reg": {}})
        entry["r"].append(r)
        if solutions[k] is not None:
            _collect(entry, model, experiments[k], solutions[k], name, r)
    return {name: _summary(e) for name, e in pooled.items()}


def _collect(entry, model, exp, sol, name, r):
    """This segment's residual by phase, and beside every regressor, for pooling."""
    ok = np.isfinite(exp.outputs[name])
    regs = {n: x[ok] for n, x in regressors(model, sol, exp.t).items()}
    for ph, mask in phases(regs.get("v", np.zeros(ok.sum()))).items():
        entry["phase"].setdefault(ph, []).append(r[mask])
    for n, x in regs.items():
        rs, xs = entry["reg"].setdefault(n, ([], []))
        rs.append(r)
        xs.append(x)


def _summary(e) -> dict:
    r = np.concatenate(e["r"])
    corr = {}
    for n, (rs, xs) in e["reg"].items():
        a, b = np.concatenate(rs), np.concatenate(xs)
        if np.std(b) > 0 and np.std(a) > 0:
            corr[n] = float(np.corrcoef(a, b)[0, 1])
    rho = lag1(r)
    return {
        "rms_sigma": float(np.sqrt(np.mean(r ** 2))),
        "lag1_autocorrelation": rho,
        "white": bool(abs(rho) < 3.0 / np.sqrt(max(r.size, 1))),   # within 3σ of a white series' ρ₁
        "rms_sigma_by_phase": {ph: float(np.sqrt(np.mean(np.concatenate(v) ** 2)))
                               for ph, v in e["phase"].items() if sum(x.size for x in v)},
        "correlations": dict(sorted(corr.items(), key=lambda kv: -abs(kv[1]))[:5]),
    }
