"""hydro show-code CIRCUIT: the generated right-hand side, readable by name."""
from __future__ import annotations

from pathlib import Path

import typer

from .common import user_errors
from .app import app


@app.command("show-code")
@user_errors
def show_code(
    circuit: Path = typer.Argument(..., help="circuit YAML file"),
    kernels: bool = typer.Option(False, "--kernels", help="also print the component kernels and constants"),
):
    """Print the generated rhs: a comment per component, every index read named, the state order."""
    from hydrolib.api import load_model

    model, _ = load_model(circuit)
    source = model.source
    print(source if kernels else source[source.index("@jit\ndef rhs("):])
