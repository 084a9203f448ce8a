"""hydro components [TYPE]: the library, from the same declarations the compiler uses."""
from __future__ import annotations

from typing import Optional

import typer
from rich.markup import escape
from rich.table import Table

from .common import out, user_errors
from .app import app


@app.command()
@user_errors
def components(type_: Optional[str] = typer.Argument(None, metavar="TYPE", help="one component type")):
    """List component types, or one type's ports, parameters and effects."""
    from hydrolib.read.catalogue import describe, types

    if type_ is None:
        table = Table(title="hydro components")
        table.add_column("type")
        table.add_column("what it is")
        for name, doc in types():
            table.add_row(name, escape(doc))   # '[lo, hi]' in a doc is text, not markup
        out.print(table)
        return
    info = describe(type_)
    out.print(f"[bold]{info['type']}[/bold]: {escape(info['doc'])}")
    for title, cols, rows in info["sections"]:
        table = Table(title=escape(title))
        for c in cols:
            table.add_column(c)
        for r in rows:
            table.add_row(*(escape(str(c)) for c in r))
        out.print(table)
