"""hydro report CIRCUIT: the engineering report in HTML with its PNG figures."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape

from .common import out, out_dir, parse_sets, user_errors
from .app import app


@app.command()
@user_errors
def report(
    circuit: Path = typer.Argument(..., help="circuit YAML file"),
    with_: Optional[list[Path]] = typer.Option(None, "--with", help="an optimize or calibrate result folder (repeatable)"),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="NAME=VALUE circuit parameter"),
    out_: Optional[Path] = typer.Option(None, "--out", help="output folder (default out/<circuit>/report/)"),
):
    """Sizing, simulation and any optimisation/calibration results in one offline HTML page."""
    from hydrolib.read.circuit import load_circuit
    from reports.render import build_report
    folder = out_ or out_dir(None, load_circuit(circuit).name, "report")
    page = build_report(circuit, Path(folder), with_, parse_sets(set_))
    out.print(f"report: {escape(str(page))}")
