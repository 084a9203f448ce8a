"""hydro simulate CIRCUIT: the dynamic model of section 3 over the lift/lower cycle."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.markup import escape
from rich.table import Table

from .common import console, out, out_dir, parse_sets, user_errors, write_json
from .app import app


@app.command()
@user_errors
def simulate(
    circuit: Path = typer.Argument(..., help="circuit YAML file"),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="NAME=VALUE circuit parameter (unit optional; bare = SI)"),
    t_end: Optional[float] = typer.Option(None, "--t-end", help="simulated time \\[s] (default: the circuit's)"),
    out_: Optional[Path] = typer.Option(None, "--out", help="output folder (default out/<circuit>/)"),
    json_: Optional[Path] = typer.Option(None, "--json", help="write the summary as JSON here"),
    plain: bool = typer.Option(False, "--plain-python", help="run the plain-Python right-hand side (debugging)"),
    fmt: str = typer.Option("csv", "--format", help="results file: csv | mat (scipy.io) | h5 (h5py) | parquet (pyarrow); units and the circuit's hash as metadata"),
    output_rate: Optional[float] = typer.Option(None, "--output-rate", help="samples written per second \\[Hz] (default: the circuit's solver: output_rate, else 1000)"),
    check_convergence: bool = typer.Option(False, "--check-convergence", help="run again at a tenth of every tolerance and report how far each metric moves"),
    no_figures: bool = typer.Option(False, "--no-figures", help="write no figures (a scripted run: results, summary.json and energy.csv only)"),
):
    """Simulate; write results.csv, figures of the declared outputs and summary.json with the declared metrics."""
    from hydrolib.api import run_simulation

    with Progress(TextColumn("simulating"), BarColumn(), TextColumn("{task.fields[t]:.1f} s"),
                  TimeElapsedColumn(), console=console, transient=True) as bar:
        task = bar.add_task("sim", total=1.0, t=0.0)
        result = run_simulation(circuit, parse_sets(set_), t_end, lambda d: out_dir(out_, d),
                                compiled=not plain, fmt=fmt, output_rate=output_rate,
                                check_convergence=check_convergence, figures=not no_figures,
                                progress=lambda t, te: bar.update(task, completed=t / te, t=t))
    table = Table(title=f"{result['circuit']}: simulation summary")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for k, (v, unit) in result["table"].items():
        table.add_row(escape(k), escape(f"{v:.4g} {unit if unit != '-' else ''}".strip()))
    out.print(table)
    conv = result["summary"].get("convergence")
    if conv and not conv["worst"]:
        out.print("convergence: the circuit declares no metric to compare")
    elif conv:
        out.print(escape(f"convergence: at rtol {conv['tight_rtol']:g} (a tenth of every tolerance) the metric that moves "
                         f"most is {conv['worst']}, by {conv['worst_change']:.3%}"))
    for w in result["warnings"]:
        out.print(f"[yellow]warning:[/yellow] {escape(w)}")
    files = [Path(result["summary"]["results"]).name] + [Path(f).name for f in result["figures"]]
    out.print(escape(f"results in {result['out']}/ ({', '.join(files)})"))
    if result["figures"]:
        out.print(escape(f"open first: {result['figures'][0]} (the first declared output's figure)"))
    write_json(json_, result["summary"])
