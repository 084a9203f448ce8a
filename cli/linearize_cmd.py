"""hydro linearize CIRCUIT: the modes of the circuit at a state, and a frequency response."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape
from rich.table import Table

from .common import out, out_dir, parse_sets, user_errors, write_json
from .app import app


@app.command()
@user_errors
def linearize(
    circuit: Path = typer.Argument(..., help="circuit YAML file"),
    at: float = typer.Option(0.0, "--at", help="time \\[s] of the state, in a simulation from rest (0: at rest)"),
    input_: Optional[str] = typer.Option(None, "--input", help="a parameter to drive (a source's value, a $parameter) for the frequency response"),
    output: Optional[str] = typer.Option(None, "--output", help="a declared output for the frequency response"),
    grid: bool = typer.Option(False, "--grid", help="also map the least damping ratio at the operating point near --at over the optimize: variables"),
    set_: Optional[list[str]] = typer.Option(None, "--set", help="NAME=VALUE circuit parameter (e.g. boom.initial_stroke=0.5m)"),
    out_: Optional[Path] = typer.Option(None, "--out", help="output folder (default out/<circuit>/linearize/)"),
    json_: Optional[Path] = typer.Option(None, "--json", help="write the modes as JSON here"),
):
    """Jacobian at a state: eigenvalues as natural frequencies and damping ratios; Bode plot from --input to --output."""
    from hydrolib.api import run_linearization

    r = run_linearization(circuit, parse_sets(set_), at, lambda name: out_dir(out_, name, "linearize"),
                          input_, output, grid)
    table = Table(title=f"{r['circuit']}: modes at t = {at:g} s")
    for c in ("ω_n [rad/s]", "f [Hz]", "ζ", "states that move most"):
        table.add_column(escape(c), justify="right" if c != "states that move most" else "left")
    for m in r["modes"]:
        if not m["zero"]:   # the zero modes of integrators and positions: no dynamics
            table.add_row(f"{m['natural_frequency']:.4g}", f"{m['natural_frequency'] / 6.283185307179586:.4g}",
                          f"{m['damping_ratio']:.3g}" + ("" if m["oscillatory"] else " (real)"),
                          escape(", ".join(m["states"])))
    out.print(table)
    if not r["modes"]:
        out.print("the circuit has no states: no modes (its outputs follow its inputs at once)")
    elif all(m["zero"] for m in r["modes"]):
        out.print("every mode is a zero mode (integrators and positions): no dynamics at this state")
    unstable = [m for m in r["modes"] if m["damping_ratio"] < 0 and not m["zero"] and not m["drift"]]
    for m in r["modes"]:
        if m["drift"] and m["damping_ratio"] < 0:
            out.print(escape(f"note: a mode of {', '.join(m['states'])} grows with an e-folding time of "
                             f"{1 / m['natural_frequency']:.3g} s, over 10 times the cycle: a drift, not an instability"))
    if unstable:
        out.print(f"[yellow]warning:[/yellow] {len(unstable)} mode(s) with negative damping: the state is unstable")
    figures = ", ".join(Path(f).name for f in r.get("figures", []))
    out.print(escape(f"results in {r['out']}/ (linearize.json{', ' + figures if figures else ''})"))
    write_json(json_, {k: v for k, v in r.items() if k != "out"})
