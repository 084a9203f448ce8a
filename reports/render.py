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

from hydrolib.component import hook
from hydrolib.errors import HydroError

HERE = Path(__file__).parent

GENERAL = "Lumped parameters: one pressure per net (eq. 7), no line dynamics beyond the declared volumes."


def assumptions(spec) -> list[str]:
    """The general one, then each component type's own, once per type present (the component says)."""
    out = [GENERAL]
    for comp in [spec.fluid, *spec.components.values()]:
        out += [a for a in hook(comp, "assumptions", ()) if a not in out]   # what its model leaves out
    return out


def version() -> str:
    try:
        return metadata.version("hydro")
    except metadata.PackageNotFoundError:
        return "unknown (not installed)"


def build_report(circuit: Path, out: Path, with_dirs: list[Path] | None = None, sets=None) -> Path:
    """Run sizing and simulation, read the result folders, render DIR/index.html."""
    from hydrolib.api import load_model
    from hydrolib.results.provenance import parameter_rows
    from hydrolib.results.schematic import schematic_figure

    circuit = Path(circuit)
    out.mkdir(parents=True, exist_ok=True)
    model, _ = load_model(circuit, sets)
    ctx = {"circuit": model.spec.name, "description": (model.spec.source.data or {}).get("description", ""),
           "file": circuit.name, "sha256": hashlib.sha256(circuit.read_bytes()).hexdigest(),
           "date": _dt.datetime.now().strftime("%Y-%m-%d %H:%M"), "version": version(),
           "assumptions": assumptions(model.spec)}
    ctx.update(_sizing_and_simulation(model, circuit, sets, out))
    png = schematic_figure(model.spec, out / "schematic.png", _pressure_ranges(out / "simulation" / "results.csv"))
    ctx["schematic"] = _rel(png, out)
    ctx["schematic_crossings"] = json.loads(png.with_suffix(".json").read_text())["crossings"]
    svg = png.with_suffix(".svg").read_text()
    ctx["schematic_svg"] = svg[svg.index("<svg"):]          # inline: zoomable, its net names searchable
    ctx.update(_results(model, with_dirs or [], out))
    ctx["parameters"] = parameter_rows(model, {n: f"{p['value']:.5g} {p['unit']}" for c in ctx["calibrations"]
                                               for n, p in c["fit"].items()}, sets)
    ctx["sets"] = [f"{k}={v}" for k, v in (sets or {}).items()]   # the hash is the file's: these change it
    ctx["sections"] = _numbered(ctx)
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(HERE / "templates"),
                             autoescape=jinja2.select_autoescape(["html", "j2"]), undefined=jinja2.StrictUndefined)
    env.filters["num"] = lambda v, d=4: "–" if v is None else (f"{v:.{d}g}" if isinstance(v, float) else v)
    shutil.copy(HERE / "templates" / "report.css", out / "report.css")
    page = out / "index.html"
    page.write_text(env.get_template("report.html.j2").render(**ctx))
    return page


def _numbered(ctx) -> dict[str, str]:
    """Section numbers for the sections that have content, in order (1, 2, 3 ... without gaps)."""
    present = ["circuit", *(k for k in ("sizing", "simulation") if ctx.get(k)),
               *(k for k in ("optimisations", "calibrations", "linearisations", "robustness") if ctx.get(k)),
               "assumptions"]
    return {k: str(i) for i, k in enumerate(present, 1)}


def _sizing_and_simulation(model, circuit, sets, out: Path) -> dict:
    from hydrolib.api import run_simulation, run_sizing
    ctx = {}
    if "sizing" in model.spec.sections:
        sz = run_sizing(circuit, lambda name: _sub(out, "sizing"))
        ctx["sizing"] = {"rows": sz["results"], "notes": sz["notes"], "warnings": sz["warnings"],
                         "missing": sz["missing"], "figures": [_rel(f, out) for f in sz["figures"]]}
    if _data_driven(model.spec):
        return ctx   # its inputs come only from measured data: a run without data says nothing
    sim = run_simulation(circuit, sets, None, lambda name: _sub(out, "simulation"))
    metrics = sim["summary"]["metrics"]
    if metrics or sim["figures"]:
        ctx["simulation"] = {"table": [(k, v, u) for k, (v, u) in sim["table"].items()],
                             "figures": [_rel(f, out) for f in sim["figures"]], "warnings": sim["warnings"],
                             "t_end": sim["summary"]["t_end"], "energy": _energy_rows(sim["summary"].get("energy"))}
    return ctx


def _pressure_ranges(results: Path) -> dict:
    """net -> (lowest, highest) pressure [bar] over the run, from results.csv's `NET.p [bar]`
    columns; nothing when there was no run."""
    if not results.exists():
        return {}
    import numpy as np
    head = results.open().readline().strip().split(",")
    cols = [k for k, h in enumerate(head) if h.endswith(".p [bar]")]
    if not cols:
        return {}
    data = np.loadtxt(results, delimiter=",", skiprows=1, usecols=cols, ndmin=2)
    return {head[k].removesuffix(".p [bar]"): (float(data[:, i].min()), float(data[:, i].max()))
            for i, k in enumerate(cols)}


def _energy_rows(energy) -> dict | None:
    """The energy audit's rows for the report: per phase, the components that take at least 0.5 %
    of what was supplied, largest first."""
    if not energy:
        return None
    rows = []
    for phase, row in energy["phases"].items():
        comps = sorted(row["components"].items(), key=lambda kv: -abs(kv[1]["loss_J"] or kv[1]["net_J"]))
        for name, c in comps:
            kept = c["loss_J"] if c["role"] in ("loss", "source") else c["net_J"]
            if abs(c["share"]) >= 0.005:
                rows.append({"phase": phase, "name": name, "role": c["role"], "in": c["in_J"] / 1e3,
                             "out": c["out_J"] / 1e3, "kept": kept / 1e3, "share": 100 * c["share"]})
    return {"supplied_J": energy["supplied_J"], "balance": energy["balance"], "rows": rows}


def _data_driven(spec) -> bool:
    """Some declared input has no driver but the data (a bench that replays measurements)."""
    for sig in spec.inputs.values():
        ports = spec.nets.get(sig.ref, [])
        if not any(spec.components[c].port(p).role == "out" for c, p in ports):
            return True
    return False


def _results(model, with_dirs, out: Path) -> dict:
    """Optimisation and calibration result folders, their figures copied beside the report."""
    ctx = {"optimisations": [], "calibrations": [], "linearisations": [], "robustness": []}
    for k, folder in enumerate(map(Path, with_dirs)):
        _same_circuit(folder, model.spec.name)
        if (folder / "optimize.json").exists():
            ctx["optimisations"].append(_optimisation(folder, out / f"with{k}"))
        elif (folder / "calibration.json").exists():
            ctx["calibrations"].append(_calibration(folder, out / f"with{k}"))
        elif (folder / "linearize.json").exists():
            ctx["linearisations"].append(_linearisation(folder, out / f"with{k}"))
        elif (folder / "robustness.json").exists():
            ctx["robustness"].append(_robustness(folder, out / f"with{k}"))
        else:
            raise HydroError(f"--with {folder}: no {', '.join(RESULTS)} in it")
    return ctx


RESULTS = ("optimize.json", "calibration.json", "linearize.json", "robustness.json")


def _linearisation(folder: Path, dest: Path) -> dict:
    payload = _load(folder / "linearize.json")
    if not isinstance(payload.get("modes"), list):
        raise HydroError("--with: a linearisation result without modes (cut short?)", str(folder / "linearize.json"))
    top = max((m["natural_frequency"] for m in payload["modes"]), default=0.0)
    modes = [m for m in payload["modes"] if m["natural_frequency"] > 1e-9 * top]
    return {"folder": str(folder), "at": payload.get("at", 0.0), "modes": modes,
            "figures": _copy_figures(folder, dest)}


def _robustness(folder: Path, dest: Path) -> dict:
    payload = _load(folder / "robustness.json")
    if not isinstance(payload.get("metrics"), dict) or "samples" not in payload:
        raise HydroError("--with: a robustness result without metrics (cut short?)", str(folder / "robustness.json"))
    return {"folder": str(folder), **payload, "figures": _copy_figures(folder, dest)}


def _load(path: Path) -> dict:
    """A result file, or a one-line error naming it (corrupt, truncated, or not hydro's)."""
    try:
        payload = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise HydroError(f"--with: cannot read this result file ({exc})", str(path)) from None
    if not isinstance(payload, dict):
        raise HydroError("--with: not a hydro result file", str(path))
    return payload


def _same_circuit(folder: Path, name: str) -> None:
    if not folder.is_dir():
        raise HydroError(f"--with takes a result folder (holding {' or '.join(RESULTS)})", str(folder))
    for f in RESULTS:
        if (folder / f).exists():
            other = _load(folder / f).get("circuit", name)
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
    payload = _load(folder / "optimize.json")
    concepts = payload.get("concepts", [payload])
    if not payload.get("table3") or "variables" not in payload or \
            not all(isinstance(c, dict) and "nominal" in c for c in concepts):
        raise HydroError("--with: an optimisation result of another hydro version, or cut short", str(folder / "optimize.json"))
    c0 = concepts[0]
    variables = payload["variables"]
    conditions = list(dict.fromkeys(k for c in concepts for k in c["conditions"]))
    return {"folder": str(folder), "table3": payload["table3"], "concepts": concepts, "variables": variables,
            "conditions": conditions, "nominal": c0["nominal"], "units": c0["metric_units"],
            "load_unit": c0.get("load_unit"), "figures": _copy_figures(folder, dest)}


def _calibration(folder: Path, dest: Path) -> dict:
    payload = _load(folder / "calibration.json")
    missing = {"verdict", "selected", "fit", "error_before", "error_after", "candidates"} - set(payload)
    if missing:
        raise HydroError(f"--with: a calibration result without {', '.join(sorted(missing))} (cut short?)",
                         str(folder / "calibration.json"))
    return {"folder": str(folder), **payload, "figures": _copy_figures(folder, dest)}
