"""The engineering report: the library makes the numbers and figures, this only lays them out.

`build_report` runs sizing and simulation for the circuit, reads any optimisation or calibration
result folders it is given (their optimize.json / calibration.json and PNGs), and renders one
offline HTML page (jinja2, autoescaped) with the figures beside it and a print stylesheet.
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import json
import shutil
from importlib import metadata
from pathlib import Path

import jinja2

from hydrolib.errors import HydroError

HERE = Path(__file__).parent

ASSUMPTIONS = [
    "Lumped parameters: one pressure per net (eq. 7), no line dynamics beyond the declared volumes.",
    "Turbulent orifice law Q = ξ·Cv·√Δp (eq. 4), made laminar below the fluid's laminar_pressure_drop.",
    "CBV opening follows the static pressure balance of eq. 13 (no spool dynamics), as in the paper.",
    "DCV spool as a 2nd-order system (eq. 17); the compensator holds p_0 across the metering edge (eq. 18-19).",
    "Friction as eq. 8-9: static plus pressure-dependent, smoothed over v_0; no Stribeck effect.",
    "Constant effective bulk modulus unless the fluid's entrained_air effect is on; no cavitation model "
    "(pressures may go below zero, as in the paper's Fig. 12).",
    "Feedforward control only (K_p = K_i = 0) unless the circuit says otherwise, as in Fig. 11-13.",
]


def version() -> str:
    try:
        return metadata.version("hydro")
    except metadata.PackageNotFoundError:
        return "unknown (not installed)"


def build_report(circuit: Path, out: Path, with_dirs: list[Path] | None = None, sets=None) -> Path:
    """Run sizing and simulation, read the result folders, render DIR/index.html."""
    from hydrolib.api import load_model
    from hydrolib.inventory import parameter_rows
    from hydrolib.schematic import schematic_figure

    circuit = Path(circuit)
    out.mkdir(parents=True, exist_ok=True)
    model, _ = load_model(circuit, sets)
    ctx = {"circuit": model.spec.name, "description": (model.spec.source.data or {}).get("description", ""),
           "file": circuit.name, "sha256": hashlib.sha256(circuit.read_bytes()).hexdigest(),
           "date": _dt.datetime.now().strftime("%Y-%m-%d %H:%M"), "version": version(),
           "assumptions": ASSUMPTIONS, "schematic": _rel(schematic_figure(model.spec, out / "schematic.png"), out)}
    ctx.update(_sizing_and_simulation(model, circuit, sets, out))
    ctx.update(_results(model, with_dirs or [], out))
    ctx["parameters"] = parameter_rows(model, {n for c in ctx["calibrations"] for n in c["fit"]})
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(HERE / "templates"),
                             autoescape=jinja2.select_autoescape(["html", "j2"]), undefined=jinja2.StrictUndefined)
    env.filters["num"] = lambda v, d=4: "–" if v is None else (f"{v:.{d}g}" if isinstance(v, float) else v)
    shutil.copy(HERE / "templates" / "report.css", out / "report.css")
    page = out / "index.html"
    page.write_text(env.get_template("report.html.j2").render(**ctx))
    return page


def _sizing_and_simulation(model, circuit, sets, out: Path) -> dict:
    from hydrolib.api import run_simulation, run_sizing
    ctx = {}
    if "sizing" in model.spec.sections:
        sz = run_sizing(circuit, lambda name: _sub(out, "sizing"))
        ctx["sizing"] = {"rows": sz["results"], "notes": sz["notes"], "warnings": sz["warnings"],
                         "figure": _rel(sz["figure"], out)}
    sim = run_simulation(circuit, sets, None, lambda name: _sub(out, "simulation"))
    ctx["simulation"] = {"table": [(k, v, u) for k, (v, u) in sim["table"].items()],
                         "figures": [_rel(f, out) for f in sim["figures"]]}
    return ctx


def _results(model, with_dirs, out: Path) -> dict:
    """Optimisation and calibration result folders, their figures copied beside the report."""
    ctx = {"optimisations": [], "calibrations": []}
    for k, folder in enumerate(map(Path, with_dirs)):
        _same_circuit(folder, model.spec.name)
        if (folder / "optimize.json").exists():
            ctx["optimisations"].append(_optimisation(folder, out / f"with{k}"))
        elif (folder / "calibration.json").exists():
            ctx["calibrations"].append(_calibration(folder, out / f"with{k}"))
        else:
            raise HydroError(f"--with {folder}: no optimize.json or calibration.json in it")
    return ctx


def _same_circuit(folder: Path, name: str) -> None:
    for f in ("optimize.json", "calibration.json"):
        if (folder / f).exists():
            other = json.loads((folder / f).read_text()).get("circuit", name)
            if other != name:
                raise HydroError(f"--with {folder}: these are results of circuit '{other}', not '{name}'")


def _sub(out: Path, name: str) -> Path:
    d = out / name
    d.mkdir(parents=True, exist_ok=True)
    return d


def _rel(path, out: Path) -> str:
    return Path(path).resolve().relative_to(out.resolve()).as_posix()


def _copy_figures(folder: Path, dest: Path) -> list[str]:
    """The result folder's PNGs, copied beside the report (so it stays readable offline)."""
    dest.mkdir(parents=True, exist_ok=True)
    return [_rel(shutil.copy(png, dest / png.name), dest.parent) for png in sorted(folder.glob("*.png"))]


def _optimisation(folder: Path, dest: Path) -> dict:
    payload = json.loads((folder / "optimize.json").read_text())
    concepts = payload.get("concepts", [payload])
    return {"folder": str(folder), "table3": payload["table3"], "concepts": concepts,
            "O_nom": concepts[0]["O_nom"], "figures": _copy_figures(folder, dest)}


def _calibration(folder: Path, dest: Path) -> dict:
    payload = json.loads((folder / "calibration.json").read_text())
    return {"folder": str(folder), **payload, "figures": _copy_figures(folder, dest)}
