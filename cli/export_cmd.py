"""hydro export CIRCUIT --fmu FILE: the compiled circuit as a self-contained FMI 2.0 FMU."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape

from .common import out, parse_sets, user_errors, write_json
from .app import app


@app.command()
@user_errors
def export(
    circuit: Path = typer.Argument(..., help="circuit YAML file"),
    fmu: Path = typer.Option(..., "--fmu", help="the FMU file to write (FMI 2.0)"),
    fmi_type: str = typer.Option("both", "--fmi-type", help="me (model exchange: the host integrates), cs "
                                 "(co-simulation: hydro's RODAS4 inside) or both, one binary each"),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="NAME=VALUE circuit parameter (the exported design)"),
    json_: Optional[Path] = typer.Option(None, "--json", help="write what the FMU holds as JSON here"),
):
    """Translate the right-hand side to C, compile it with the FMI wrapper, and zip it as an FMU."""
    from hydrolib.api import run_export

    from hydrolib.folder_lock import folder_lock
    if fmu.parent.is_dir():   # a missing folder is refused by run_export, which makes none
        folder_lock(fmu.parent)
    r = run_export(circuit, parse_sets(set_), fmu, fmi_type)
    out.print(escape(f"{r['fmu']}: {r['kind']}; {r['states']} states, {len(r['parameters'])} parameters, "
                     f"inputs: {', '.join(r['inputs']) or 'none'}; outputs: {', '.join(r['outputs']) or 'none'}"))
    write_json(json_, r)
