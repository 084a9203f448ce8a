"""hydro compare / hydro calibrate: the model against measured data (CSV, data-format.md)."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape
from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
from rich.table import Table

from .common import console, out, out_dir, parse_sets, user_errors, write_json
from .app import app


def _error_table(title, errors: dict[str, dict]) -> Table:
    table = Table(title=title)
    table.add_column("signal")
    one = len(errors) == 1     # a single model against data: also its offset (mean error)
    for label in errors:
        table.add_column(escape(f"RMS {label}"), justify="right")
        table.add_column(escape(f"NRMSE {label}"), justify="right")
    if one:
        table.add_column("mean error", justify="right")
        table.add_column("RMS about it", justify="right")
    first = next(iter(errors.values()))
    for name in first["signals"]:
        row = [escape(name)]
        for e in errors.values():
            s = e["signals"][name]
            row += [escape(f"{s['rms']:.4g} {s['unit']}"), f"{s['nrmse']:.4f}"]
        if one:
            row += [escape(f"{s['bias']:+.3g} {s['unit']}"), escape(f"{s['rms_about_bias']:.4g} {s['unit']}")]
        table.add_row(*row)
    table.add_row("total", *sum(([ "", f"{e['total_nrmse']:.4f}"] for e in errors.values()), []),
                  *(["", ""] if one else []))
    return table


def _readable(value: float, unit: str) -> tuple[str, float]:
    """(unit, factor) for the console: a force under 1 kN in N (1.43 N, not 0.001432 kN)."""
    if unit == "kN" and abs(value) < 1.0:
        return "N", 1e3
    return ("" if unit == "-" else unit), 1.0


@app.command()
@user_errors
def compare(
    circuit: Path = typer.Argument(..., help="circuit YAML file"),
    data: list[Path] = typer.Argument(..., help="measured CSV file(s)"),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="NAME=VALUE circuit parameter"),
    out_: Optional[Path] = typer.Option(None, "--out", help="output folder (default out/<circuit>/compare/)"),
    json_: Optional[Path] = typer.Option(None, "--json", help="write E as JSON here"),
    output_rate: Optional[float] = typer.Option(None, "--output-rate", help="also draw the model at this rate \\[Hz] "
                                                "between the data's samples (the errors stay at the samples)"),
):
    """Simulate the circuit driven by the data; RMS and NRMSE per signal, overlay and residual plots."""
    from hydrolib.analyses.calibrate.run import run_compare
    payload = run_compare(circuit, data, parse_sets(set_), lambda name: out_dir(out_, name, "compare"), output_rate)
    out.print(_error_table("model against data", {"": payload}))
    for f, per in payload["files"].items():   # the second way: the sensor's offset read at rest
        for name, st in per.get("standstill", {}).items():
            console.print(escape(f"{f} {name}: " + (
                f"with the offset read at rest ({st['offset']:+.3g} {st['unit']} over {st['seconds']:.2g} s, "
                f"{st['rows']} samples) {st['rms']:.4g} {st['unit']} RMS" if st["offset"] is not None
                else st["why"])))
    for f, cols in payload["ignored_columns"].items():
        console.print(escape(f"{f}: columns matching nothing in the circuit, ignored: {', '.join(cols)}"))
    write_json(json_, payload)


@app.command()
@user_errors
def calibrate(
    circuit: Path = typer.Argument(..., help="circuit YAML file with a calibration: section"),
    data: list[Path] = typer.Argument(..., help="measured CSV file(s), fitted jointly"),
    fit: Optional[list[str]] = typer.Option(None, "--fit", help="NAME or NAME=LO:HI to fit (replaces the section's list)"),
    effects: str = typer.Option("auto", "--effects", help="auto | none | comma-separated component.effect list"),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="NAME=VALUE circuit parameter"),
    out_: Optional[Path] = typer.Option(None, "--out", help="output folder (default out/<circuit>/calibrate/)"),
    json_: Optional[Path] = typer.Option(None, "--json", help="write the result as JSON here"),
    workers: Optional[int] = typer.Option(None, "--workers", help="threads for the candidate fits (default: two a core)"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler ADDRESS (needs the extra: pip install 'hydro\\[dask]')"),
):
    """Fit, analyse the residual, add the missing effects the data ask for; before and after."""
    from hydrolib.analyses.calibrate.run import run_calibration
    chosen = effects if effects in ("auto", "none") else [e.strip() for e in effects.split(",") if e.strip()]
    with Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                  console=console, transient=True) as bar:
        task = bar.add_task("fitting the declared model")
        payload = run_calibration(circuit, data, parse_sets(set_), lambda name: out_dir(out_, name, "calibrate"),
                                  fit_options=fit, effects=chosen, workers=workers, scheduler=scheduler,
                                  progress=lambda text: bar.update(task, description=f"candidate refits, {text}"))
    fits = Table(title="fitted parameters (after)")
    for col in ("parameter", "value", "± stderr"):
        fits.add_column(col, justify="left" if col == "parameter" else "right")
    for name, p in payload["fit"].items():
        unit, k = _readable(p["value"], p["unit"])
        fits.add_row(escape(name), escape(f"{k * p['value']:.5g} {unit}".strip()),
                     escape(f"{k * p['stderr']:.2g} {unit}".strip()) if p['stderr'] is not None else "not identifiable")
    out.print(fits)
    for est in (payload.get("paper_estimate") or {}).values():
        out.print(escape(f"{est['doc']}: {est['value']:.5g} {est['unit']} ({est['samples']} samples)"))
    ranking = Table(title="candidate effects")
    for col in ("round", "effect", "total NRMSE", "ΔBIC", "accepted"):
        ranking.add_column(col, justify="left" if col == "effect" else "right")
    for c in sorted(payload["candidates"], key=lambda c: (c["round"], c["delta_bic"])):
        name = f"{c['component']}.{c['effect']}" + (f" + {c['with']}" if c.get("with") else "")
        ranking.add_row(str(c["round"]), escape(name), f"{c['total_nrmse']:.4f}",
                        f"{c['delta_bic']:.1f}", "yes" if c["accepted"] else "")
    if payload["candidates"]:   # none where the declared model's residual is already white at the noise
        out.print(ranking)
    out.print(_error_table("error before and after", {"before": payload["error_before"], "after": payload["error_after"]}))
    hand = payload.get("hand_fit")
    if hand:   # what the selection bought over the law an engineer fits by hand
        out.print(_error_table(f"beside the hand fit ({hand['law']})",
                               {"hand fit": hand["error"], "calibrated": payload["error_after"]}))
    out.print(escape(payload["verdict"]))
    out.print(escape("time: " + " · ".join(f"{k} {v:.1f} s" for k, v in payload["timings_s"].items())))
    for f, cols in payload["ignored_columns"].items():
        console.print(escape(f"{f}: columns matching nothing in the circuit, ignored: {', '.join(cols)}"))
    out.print(f"calibrated circuit: {escape(payload['calibrated_circuit'])}")
    write_json(json_, payload)
