"""hydro optimize CIRCUIT: Box's Complex method on the design problem of section 5."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.markup import escape
from rich.table import Table

from .common import console, out, out_dir, parse_sets, user_errors, write_json
from .main import app

ALL = ("dcv", "cbv+dcv", "classical")


@app.command()
@user_errors
def optimize(
    circuit: Path = typer.Argument(..., help="circuit YAML file with an optimize: section"),
    concept: Optional[list[str]] = typer.Option(None, "--concept", help="cbv+dcv | dcv | classical | all (repeatable; default cbv+dcv)"),
    min_load: Optional[float] = typer.Option(None, "--min-load", help="minimum load [kg] (default: the circuit's)"),
    search: bool = typer.Option(False, "--search-load-range", help="lower the minimum load until no design works (section 5.4)"),
    grid: bool = typer.Option(False, "--grid", help="also map e over the whole design space (heat map)"),
    variable: Optional[list[str]] = typer.Option(None, "--variable", help="NAME=LO:HI or NAME=V1,V2,... (overrides the circuit's)"),
    seed: Optional[int] = typer.Option(None, "--seed", help="random seed of the starting complex"),
    restarts: Optional[int] = typer.Option(None, "--restarts", help="independent complexes per optimisation (best kept)"),
    method: str = typer.Option("complex", "--method", help="complex (Box) | complex-rf (Krus & Andersson)"),
    workers: Optional[int] = typer.Option(None, "--workers", help="threads for the simulations (default: all cores)"),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler ADDRESS (needs hydro[dask])"),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="NAME=VALUE circuit parameter"),
    out_: Optional[Path] = typer.Option(None, "--out", help="output folder (default out/<circuit>/optimize/)"),
    json_: Optional[Path] = typer.Option(None, "--json", help="write the result as JSON here"),
    resume: bool = typer.Option(False, "--resume", help="continue from DIR/evaluations.csv of an interrupted run"),
):
    """Optimise ψ and Cv_BT (eq. 32-34); write evaluations.csv, figures and optimize.json."""
    from hydrolib.errors import HydroError
    from hydrolib.optimize.run import run_optimization
    from hydrolib.optimize.study import METHODS

    concepts = [c for item in (concept or ["cbv+dcv"]) for c in (ALL if item == "all" else [item])]
    if method not in METHODS:
        raise HydroError(f"--method must be one of {', '.join(METHODS)}, got '{method}'")
    with Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed} simulations"),
                  TimeElapsedColumn(), console=console, transient=True) as bar:
        task = bar.add_task("optimising", total=None)
        payload = run_optimization(
            circuit, parse_sets(set_), concepts, lambda name: out_dir(out_, name, "optimize"),
            min_load=min_load, search=search, grid=grid, seed=seed, restarts=restarts, variables=variable, workers=workers, resume=resume,
            method=method, scheduler=scheduler, progress=lambda k: bar.advance(task, k),
            stage=lambda text: bar.update(task, description=text))
    out.print(_table3(payload))
    folder = Path(payload["evaluations_csv"]).parent
    out.print(f"{payload['simulations']} new simulations; results in {folder}/ (evaluations.csv, optimize.json, PNGs)")
    write_json(json_, payload)


def _table3(payload) -> Table:
    """The paper's Table 3 with the numbers of this run."""
    results = payload.get("concepts", [payload])
    table = Table(title=f"hydro optimize: O_nom = {results[0]['O_nom']:.4g} bar²·s (initial design, max load)")
    for col in ("concept", "ψ", "Cv_BT [m³/s/√Pa]", "e (eq. 34)", "O/O_nom at max load", "CBV forced open",
                "load range [kg]", "evaluations"):
        table.add_column(escape(col), justify="left" if col == "concept" else "right")
    for r, row in zip(results, payload["table3"]):
        lo, hi = row["load_range_kg"]
        table.add_row(row["concept"], f"{row['psi']:g}", f"{row['cv_bt']:.3g}", f"{row['objective']:.4f}",
                      f"{row['O_over_O_nom']:.4f}" if row["O_over_O_nom"] is not None else "failed",
                      "yes" if row["cbv_forced_open"] else "no",
                      f"{lo:.0f} – {hi:.0f}" if lo is not None else "none", str(r["evaluations"]))
    return table
