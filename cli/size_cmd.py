"""hydro size CIRCUIT: the steady-state design procedure of section 4."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape
from rich.table import Table

from .common import out, out_dir, user_errors, write_json
from .app import app


@app.command()
@user_errors
def size(
    circuit: Path = typer.Argument(..., help="circuit YAML file with a sizing: section"),
    json_: Optional[Path] = typer.Option(None, "--json", help="write the results as JSON here"),
    out_: Optional[Path] = typer.Option(None, "--out", help="output folder (default out/<circuit>/sizing/)"),
    check: bool = typer.Option(False, "--check", help="exit 1 if a rule fails (for CI)"),
):
    """Required vs declared for every component's rules, with pass/fail and the paper's equation."""
    from hydrolib.api import MARGIN, run_sizing

    res = run_sizing(circuit, lambda name: out_dir(out_, name, "sizing"))
    table = Table(title=f"{res['circuit']}: steady-state design (section 4)")
    for col in ("quantity", "required", "declared", "margin", "", "equation"):
        table.add_column(col)
    for name, r in res["results"].items():
        mark = {True: "[green]pass[/green]", False: "[red]FAIL[/red]", None: ""}[r["ok"]]
        table.add_row(f"{escape(name)}\n[dim]{escape(r['what'])}[/dim]", r["display"], r["declared_display"],
                      r["margin"], mark, escape(r["equation"]))
    out.print(table)
    out.print(f"[dim]{escape(MARGIN)}[/dim]")
    for w in res["warnings"]:
        out.print(f"[yellow]warning:[/yellow] {escape(w)}")
    for m in res["missing"]:
        out.print(f"[yellow]not applied:[/yellow] {escape(m)}")
    for n in res["notes"]:
        out.print(f"[dim]note:[/dim] {escape(n)}")
    for f in res["figures"]:
        out.print(f"figure: {escape(f)}")
    write_json(json_, res["payload"])
    if check and res["payload"]["failed"]:
        raise typer.Exit(1)
