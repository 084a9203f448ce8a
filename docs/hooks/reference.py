"""MkDocs hook: the reference pages, made at every build from the code that reads what they
describe, so they cannot drift: the circuit format (every section and its keys, from the
constants the readers check against), one page of every component (from its declarations), and
the command line (from the typer app). The pages are written into docs/reference/ before MkDocs
reads the docs folder; they are not kept in git."""
from __future__ import annotations

from pathlib import Path

REFERENCE = Path(__file__).resolve().parents[1] / "reference"


def on_pre_build(config, **kwargs) -> None:   # MkDocs' event: before the docs folder is read
    REFERENCE.mkdir(exist_ok=True)
    for name, text in pages().items():
        path = REFERENCE / name
        if not path.exists() or path.read_text() != text:
            path.write_text(text)


def pages() -> dict[str, str]:
    return {"circuit-format.md": circuit_format(), "components.md": components(), "cli.md": cli(),
            "json-outputs.md": json_outputs()}


def _table(rows, head) -> str:
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(str(c).replace("|", "\\|").replace("\n", " ") for c in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def circuit_format() -> str:
    from hydrolib.analyses.calibrate.spec import SETTINGS as CALIBRATION
    from hydrolib.analyses.metrics import KEYS as METRIC, KINDS
    from hydrolib.analyses.optimize.problem import SETTINGS as OPTIMIZE
    from hydrolib.analyses.robustness import DISTRIBUTIONS, SETTINGS as ROBUSTNESS
    from hydrolib.analyses.sizing import INPUTS
    from hydrolib.read.circuit import SECTIONS
    from hydrolib.read.solver_section import KEYS as SOLVER
    what = {"name": "the circuit's name: a plain identifier (it names output folders)",
            "description": "one line of text", "fluid": "the oil: the `fluid` component's parameters and effects",
            "parameters": "NAME: {value, doc}: named values, written `$NAME` anywhere, set with `--set NAME=VALUE`",
            "components": "NAME: {type, parameters..., effects, choices}: see [Components](components.md)",
            "connections": "NET: [component.port, ...]: the nets", "inputs": "NAME: {net, unit}: signal nets a data column may drive",
            "outputs": "NAME: {signal, unit}: what results files, figures and comparisons show",
            "initial": "NET: pressure, or `hold` (the pressure that holds the mechanisms at rest)",
            "metrics": "t_end and NAME: {kind, signal, window, ...}: named numbers of a run",
            "sizing": "the design inputs of section 4; a function's own under its component's name",
            "optimize": "the design problem of section 5", "calibration": "what `hydro calibrate` fits",
            "robustness": "the tolerances `hydro robustness` draws and the limits it judges",
            "ratings": "NET: pressure: the rated pressure of what is on a net (warned above it)",
            "solver": "how accurately and how densely a run is computed", "phases": "NAME: [start, end]: the duty cycle's stretches"}
    out = ["# The circuit format\n", "A circuit is one YAML file of these sections; every value with a dimension carries its "
           "unit (`210 bar`, `100 l/min`, `125 mm`), SI inside. An unknown section or key is refused at its line, with "
           "the nearest valid name. This page is made from the code that reads the file.\n",
           _table([(f"`{s}`", what.get(s, "")) for s in SECTIONS], ["section", "what it holds"])]
    out += ["\n## metrics\n", _table([(f"`{k}`", v) for k, v in METRIC.items()], ["key", "what it holds"]),
            f"\nKinds: {', '.join(f'`{k}`' for k in KINDS)}.\n"]
    out += ["\n## sizing\n", _table([(f"`{k}`", v[1] if v[0] in (list, dict) else v[0], v[-1]) for k, v in INPUTS.items()],
                                    ["input", "quantity", "what needs it"])]
    out += ["\n## optimize\n", _table([(f"`{k}`", v) for k, v in OPTIMIZE.items()], ["key", "what it holds"])]
    out += ["\n## calibration\n", _table([(f"`{k}`", v) for k, v in CALIBRATION.items()], ["key", "what it holds"])]
    out += ["\n## robustness\n", _table([(f"`{k}`", v) for k, v in ROBUSTNESS.items()], ["key", "what it holds"]),
            "\nDistributions: " + "; ".join(f"`{d}` {{{', '.join(a)}}}" for d, a in DISTRIBUTIONS.items()) + ".\n"]
    out += ["\n## solver\n", _table([(f"`{k}`", q or "{QUANTITY: value}") for k, q in SOLVER.items()], ["key", "quantity"])]
    return "\n".join(out)


def _symbol(cls, path: Path) -> bool:
    """The type's ISO 1219 symbol as it draws itself in a schematic, at its defaults (False where it
    cannot draw without an instance's values)."""
    from hydrolib.figure_canvas import save, subplots
    from hydrolib.results.schematic import draw_sketch, sketch_of
    try:
        sketch = sketch_of(cls(name=cls.type))
    except (KeyError, TypeError, AttributeError, ValueError):
        return False
    fig, ax = subplots(figsize=(0.8 * sketch.w + 0.8, 0.8 * sketch.h + 0.4))
    draw_sketch(ax, sketch, 0.0, 0.0)
    for port, (side, at) in sketch.anchors.items():      # where its lines meet it, named
        x, y = {"left": (-sketch.w / 2, at), "right": (sketch.w / 2, at), "top": (at, sketch.h / 2),
                "bottom": (at, -sketch.h / 2)}[side]
        ax.text(x, y, port, fontsize=5, color="tab:blue", ha="center", va="center")
    ax.set_xlim(-sketch.w / 2 - 0.5, sketch.w / 2 + 0.5)
    ax.set_ylim(-sketch.h / 2 - 0.25, sketch.h / 2 + 0.25)
    ax.set_aspect("equal")
    ax.axis("off")
    save(fig, path, {"left": 0, "right": 1, "bottom": 0, "top": 1})
    return True


def _recorded() -> dict[str, dict[str, str]]:
    """Per component type, the signals its instances record in the bundled circuits (name: quantity)."""
    from hydrolib.loading import load_model
    root = Path(__file__).resolve().parents[2]
    out: dict[str, dict[str, str]] = {}
    for path in sorted((root / "circuits").glob("*.yaml")):
        model, _ = load_model(path)
        lay = model.layout
        for name, q in [*zip(lay.records, lay.record_quantity), *zip(lay.states, lay.state_quantity)]:
            comp, _, signal = name.partition(".")
            if comp in model.spec.components and not signal.startswith("power_"):
                out.setdefault(model.spec.components[comp].type, {}).setdefault(signal, q)
    return out


def components() -> str:
    from hydrolib.component import REGISTRY
    from hydrolib.read.circuit import in_components
    from hydrolib.units import display_unit
    (REFERENCE / "symbols").mkdir(exist_ok=True)
    recorded = _recorded()
    out = ["# Components\n", "Every component type a circuit may name, from its own declarations: its ports, its "
           "parameters (with the unit a file writes them in, and the default; `required` where it has none), the "
           "choices it offers, its states, and its switchable effects.\n"]
    for name in sorted(REGISTRY):
        cls = REGISTRY[name]
        out.append(f"\n## {name}\n\n{cls.doc}\n")
        if in_components(cls) and _symbol(cls, REFERENCE / "symbols" / f"{name}.png"):
            out.append(f"![the {name} symbol](symbols/{name}.png)\n")
        if cls.ports:
            out.append(_table([(f"`{p.name}`", p.domain, "optional" if p.optional else "required", p.doc) for p in cls.ports],
                              ["port", "domain", "", "what"]))
        params = list(cls.params)
        if params:
            def default(p):
                if p.default is None:
                    return "required"
                if isinstance(p.default, str):
                    return f"as `{p.default}`"
                unit, k = display_unit(p.quantity)
                return f"{p.default * k:g} {unit}".strip()
            out.append("\n" + _table([(f"`{p.name}`", display_unit(p.quantity)[0] or "-", default(p), p.doc) for p in params],
                                     ["parameter", "unit", "default", "what"]))
        if cls.choices:
            out.append("\n" + _table([(f"`{k}`", ", ".join(v), v[0]) for k, v in cls.choices.items()], ["choice", "one of", "default"]))
        states = cls.states if isinstance(cls.states, tuple) else ()
        if states:
            out.append("\n" + _table([(f"`{s.name}`", s.quantity, s.doc) for s in states], ["state", "quantity", "what"]))
        signals = recorded.get(name, {})
        if signals:
            out.append("\nSignals it records (read them as `NAME.signal` in outputs and metrics; as the bundled "
                       "circuits use it, and a power per port for the energy audit): "
                       + ", ".join(f"`{k}` [{display_unit(q)[0] or '-'}]" for k, q in signals.items()) + ".\n")
        for eff in cls.effects:
            out.append(f"\n**effect `{eff.name}`**: {eff.doc}" + (f" (shows on: {eff.reveal})" if eff.reveal else "") + "\n")
            if eff.params:
                out.append("\n" + _table([(f"`{eff.name}.{p.name}`", display_unit(p.quantity)[0] or "-", p.doc) for p in eff.params],
                                         ["parameter", "unit", "what"]))
    return "\n".join(out)


def cli() -> str:
    from typer.main import get_command
    from cli.main import app
    cmd = get_command(app)
    out = ["# The command line\n", "Every `hydro` command and its options, from the command line's own "
           "definitions. A user error is one line `error: FILE:LINE:COL: key.path: message` and exit code 2.\n"]
    for name, c in cmd.commands.items():
        out.append(f"\n## hydro {name}\n\n{(c.help or '').strip()}\n")
        rows = []
        for p in c.params:
            if p.param_type_name == "argument":
                rows.append((f"`{p.name.upper()}`", "argument", ""))
            else:
                rows.append((", ".join(f"`{o}`" for o in p.opts), "option", (getattr(p, "help", "") or "").replace("\\[", "[")))
        out.append(_table(rows, ["name", "", "what"]))
    return "\n".join(out)


def _paths(node, prefix="", depth=0, out=None):
    """(key path, JSON type, an example) of a result, two levels deep (deeper ones summarised)."""
    out = [] if out is None else out
    if isinstance(node, dict) and depth < 3:
        for k, v in node.items():
            _paths(v, f"{prefix}.{k}" if prefix else k, depth + 1, out)
        return out
    kind = {dict: "object", list: "array", str: "string", bool: "boolean", int: "number", float: "number",
            type(None): "null"}[type(node)]
    example = f"{node:.6g}" if isinstance(node, float) else (str(node)[:60] if not isinstance(node, (dict, list)) else "")
    out.append((prefix, kind, example))
    return out


def json_outputs() -> str:
    """What `hydro simulate --json` and `hydro size --json` write, read off a run of the bundled crane
    at this build (so a key renamed in the code is renamed here)."""
    import tempfile
    from hydrolib.api import run_simulation, run_sizing
    root = Path(__file__).resolve().parents[2]
    with tempfile.TemporaryDirectory() as tmp:
        # with a progress callback, as the command runs it (its chunks give the command's own last digits)
        sim = run_simulation(root / "circuits" / "crane.yaml", {}, None, lambda name: Path(tmp),
                             progress=lambda t, t_end: None)["summary"]
        size = run_sizing(root / "circuits" / "crane.yaml", lambda name: Path(tmp))
    size = {k: v for k, v in size.items() if k in ("results", "notes", "warnings", "missing", "figures")}
    out = ["# JSON outputs\n", "The files scripts read, made at this build by running the bundled crane "
           "(`hydro simulate circuits/crane.yaml --json FILE`, `hydro size circuits/crane.yaml --json FILE`): "
           "every key path, its JSON type, and the crane's value. Every number is finite (strict JSON: a "
           "result that is not is refused, never written as NaN); values are in the unit the key or its "
           "`unit` names. `hydro optimize`, `calibrate`, `robustness` and `linearize` write `optimize.json` "
           "(`best`, `load_range`, `table3`, ...), `calibration.json` (`selected`, `error_after`, "
           "`calibrated_circuit`, ...), `robustness.json` and `linearize.json`, described in their guides.\n",
           "\n## summary.json (hydro simulate)\n", _table(_paths(sim), ["key", "type", "the crane's"]),
           "\n## sizing.json (hydro size)\n", _table(_paths(size), ["key", "type", "the crane's"])]
    return "\n".join(out)
