"""hydro robustness CIRCUIT: the probability that a design leaves its limits under declared tolerances."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from .common import console, out, out_dir, parse_sets, user_errors, write_json
from .app import app


@app.command()
@user_errors
def robustness(
    circuit: Path = typer.Argument(..., help="circuit YAML file with a robustness: section"),
    samples: int = typer.Option(256, "--samples", help="quasi-Monte Carlo samples (a power of two balances best)"),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="NAME=VALUE circuit parameter (the design)"),
    workers: Optional[int] = typer.Option(None, "--workers", help="threads for the simulations (default: all cores)"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler ADDRESS (needs the extra: pip install 'hydro\\[dask]')"),
    out_: Optional[Path] = typer.Option(None, "--out", help="output folder (default out/<circuit>/robustness/)"),
    json_: Optional[Path] = typer.Option(None, "--json", help="write the result as JSON here"),
    resume: bool = typer.Option(False, "--resume", help="continue from DIR/evaluations.csv of an interrupted run"),
):
    """Draw the declared tolerances, simulate each sample, report P(limit left) with its 95 % interval and the sensitivities."""
    from hydrolib.api import run_robustness
    from hydrolib.errors import HydroError

    if workers is not None and workers < 1:
        raise HydroError(f"--workers must be at least 1, got {workers}")
    with Progress(TextColumn("sampling"), BarColumn(), TextColumn("{task.completed}/{task.total} simulations"),
                  TimeElapsedColumn(), console=console, transient=True) as bar:
        task = bar.add_task("samples", total=samples)
        r = run_robustness(circuit, parse_sets(set_), samples, lambda name: out_dir(out_, name, "robustness"),
                           workers=workers, scheduler=scheduler, resume=resume,
                           progress=lambda k: bar.advance(task, k))
    table = Table(title=f"{r['circuit']}: {r['samples']} samples")
    for c in ("metric", "limit", "P(left)", "95 % interval", "most sensitive to (first-order S1)"):
        table.add_column(escape(c))
    for name, m in r["metrics"].items():
        kind = "max" if "max" in m["limit"] else "min"
        s = r["sensitivities"].get(name)
        top = ", ".join(f"{k} {v:.2f}" for k, v in sorted(s.items(), key=lambda kv: -kv[1])[:3]) if s else \
            "(needs 64 samples)"
        table.add_row(escape(name), escape(f"{kind} {m['limit'][kind]:.4g} {m['limit']['unit']}"),
                      f"{m['probability']:.3f}", f"[{m['interval'][0]:.3f}, {m['interval'][1]:.3f}]", escape(top))
    out.print(table)
    if r["failed_simulations"]:
        out.print(f"[yellow]warning:[/yellow] {r['failed_simulations']} sample(s) failed to simulate; each counts "
                  "as leaving every limit")
    out.print(escape(f"{r['simulations']} new simulations; results in {Path(r['evaluations_csv']).parent}/ "
                     "(evaluations.csv, robustness.json)"))
    write_json(json_, r)
