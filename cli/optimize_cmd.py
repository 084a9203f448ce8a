"""hydro optimize CIRCUIT: Box's Complex method on the design problem of section 5."""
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
def optimize(
    circuit: Path = typer.Argument(..., help="circuit YAML file with an optimize: section"),
    concept: Optional[list[str]] = typer.Option(None, "--concept", help="a concept the circuit declares, or all (repeatable; default: the circuit's default)"),
    min_load: Optional[float] = typer.Option(None, "--min-load", help="minimum load, in the load parameter's SI unit (kg for a mass; default: the circuit's)"),
    search: bool = typer.Option(False, "--search-load-range", help="lower the minimum load until no design works (section 5.4)"),
    grid: bool = typer.Option(False, "--grid", help="also map e over the whole design space (heat map)"),
    variable: Optional[list[str]] = typer.Option(None, "--variable", help="NAME=LO:HI or NAME=V1,V2,... (overrides the circuit's)"),
    seed: Optional[int] = typer.Option(None, "--seed", help="random seed of the starting complex"),
    restarts: Optional[int] = typer.Option(None, "--restarts", help="independent complexes per optimisation (best kept)"),
    method: str = typer.Option("complex", "--method", help="complex (Box) | complex-rf (Krus & Andersson)"),
    start: Optional[str] = typer.Option(None, "--start", help="scan (default: a coarse scan, then a Complex at each of the best discrete settings) | random (the paper's single random complex)"),
    workers: Optional[int] = typer.Option(None, "--workers", help="threads for the simulations (default: all cores)"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler ADDRESS (needs the extra: pip install 'hydro\\[dask]')"),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="NAME=VALUE circuit parameter"),
    out_: Optional[Path] = typer.Option(None, "--out", help="output folder (default out/<circuit>/optimize/)"),
    json_: Optional[Path] = typer.Option(None, "--json", help="write the result as JSON here"),
    resume: bool = typer.Option(False, "--resume", help="continue from DIR/evaluations.csv of an interrupted run"),
):
    """Optimise the declared design variables (the crane: ψ and Cv_BT by eq. 32-34); write evaluations.csv, figures, optimize.json."""
    from hydrolib.errors import HydroError
    from hydrolib.analyses.optimize.run import run_optimization
    from hydrolib.analyses.optimize.study import METHODS

    if workers is not None and workers < 1:
        raise HydroError(f"--workers must be at least 1, got {workers}")
    if method not in METHODS:
        raise HydroError(f"--method must be one of {', '.join(METHODS)}, got '{method}'")
    with Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed} simulations"),
                  TimeElapsedColumn(), console=console, transient=True) as bar:
        task = bar.add_task("optimising", total=None)
        payload = run_optimization(
            circuit, parse_sets(set_), concept, lambda name: out_dir(out_, name, "optimize"),
            min_load=min_load, search=search, grid=grid, seed=seed, restarts=restarts, start=start, variables=variable, workers=workers, resume=resume,
            method=method, scheduler=scheduler, progress=lambda k: bar.advance(task, k),
            stage=lambda text: bar.update(task, description=text))
    out.print(_table3(payload))
    results = payload.get("concepts", [payload])
    for r in results:
        if not r["best"]["works"]:
            out.print(f"[yellow]warning:[/yellow] {escape(r['concept'])}: no design found meets the constraints at "
                      "every case; the best shown violates them (e = penalty)")
        if not r["converged"]:
            out.print(f"[yellow]warning:[/yellow] {escape(r['concept'])}: the Complex stopped at its evaluation limit "
                      "before best and worst agreed within the tolerance (raise max_evaluations or --restarts)")
    folder = Path(payload["evaluations_csv"]).parent
    out.print(f"{payload['simulations']} new simulations; results in {escape(str(folder))}/ (evaluations.csv, optimize.json, PNGs)")
    write_json(json_, payload)


def _table3(payload) -> Table:
    """The paper's Table 3 with the numbers of this run, columns from the circuit's declarations."""
    results = payload.get("concepts", [payload])
    rows = payload["table3"]
    nominal = results[0]["nominal"]
    units = results[0]["metric_units"]
    head = ", ".join(f"{n}_nom = {v:.4g} {units.get(n, '')}" for n, v in nominal.items())
    table = Table(title=f"hydro optimize{': ' + head + ' (initial design, max load)' if head else ''}")
    variables = payload["variables"]
    vunits = payload.get("variable_units", {})
    shown = lambda v: f"{v} [{vunits[v]['unit']}]" if vunits.get(v, {}).get("unit") else v   # noqa: E731
    factor = lambda v: vunits.get(v, {}).get("factor", 1.0)   # noqa: E731
    conds = list(dict.fromkeys(k for r in results for k in r["conditions"]))
    cols = ["concept", *map(shown, variables), "e (eq. 34)", *(f"{n}/{n}_nom at max load" for n in nominal), *conds,
            f"load range [{results[0]['load_unit'] or '-'}]", "evaluations", "converged"]
    for col in cols:
        table.add_column(escape(col), justify="left" if col == "concept" else "right")
    for r, row in zip(results, rows):
        lo, hi = row["load_range_kg"]
        ratios = [f"{v:.4f}" if v is not None else "failed" for v in row["over_nominal"].values()]
        table.add_row(escape(row["concept"]), *(f"{factor(v) * row[v]:.4g}" for v in variables), f"{row['objective']:.4f}",
                      *ratios, *("yes" if r["conditions"].get(c) else "no" for c in conds),
                      _range(lo, hi, results[0]["load"]), str(r["evaluations"]), "yes" if r["converged"] else "no")
    return table


def _range(lo, hi, load) -> str:
    if load is None:
        return "one case"
    if lo is None:
        return "none (no design works at both loads)"
    return f"{lo:.0f} – {hi:.0f}"
