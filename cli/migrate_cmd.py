"""hydro migrate FILE: a circuit written for an older release rewritten into today's format."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape

from .common import out, user_errors
from .app import app


@app.command()
@user_errors
def migrate(
    circuit: Path = typer.Argument(..., help="circuit YAML file written for an older release"),
    out_: Optional[Path] = typer.Option(None, "--out", help="write the migrated circuit here (default: in place, "
                                        "the original kept as FILE.format1.yaml)"),
):
    """Rewrite retired types and keys into today's format exactly (the same physics), keeping the
    file's comments and layout; print each change."""
    from hydrolib.errors import HydroError
    from hydrolib.read.migrate import migrate_file

    if not circuit.is_file():
        raise HydroError("no such circuit file", str(circuit))
    target, changes, kept = migrate_file(circuit, out_)
    if not changes:
        out.print(escape(f"{circuit}: already in today's format; nothing changed"))
        return
    for line in changes:
        out.print(escape(f"  {line}"))
    n = len(changes)
    out.print(escape(f"{target}: migrated ({n} change{'s' if n != 1 else ''})" + (f"; the original kept as {kept}" if kept else "")))
