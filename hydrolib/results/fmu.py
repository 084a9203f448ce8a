"""`hydro export --fmu`: a self-contained FMI 2.0 FMU of a compiled circuit, model exchange,
co-simulation, or both (one binary each, one modelDescription).

The right-hand side and its kernels are translated to C (ctranslate.py) and compiled with the
system's C compiler into the FMU's binary, with a small FMI wrapper; hydro is not needed where the
FMU runs. In model exchange the host's solver integrates the states; in co-simulation hydro's own
simulation library (csolver.c_source: the rhs and solve/rodas.py in C) integrates each communication
step. Circuit parameters ($parameters) and every component parameter (`cbv.crack_pressure`) are
FMU parameters by their names; declared outputs are outputs and declared inputs are inputs, by
their names. In initialisation mode the start state is computed from the host's parameters as
simulate.initial_state does: the components' initial_kernels, then `initial: hold` solved.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
import uuid
import zipfile
from pathlib import Path
from xml.sax.saxutils import escape

from ..compile.csolver import FLAGS, c_source
from ..compile.ctranslate import translate, translate_functions
from ..errors import HydroError
from ..compile.model import signal_quantity
from ..component import hook
from ..solve.simulate import (SolverOptions, default_t_end, initial_state, initial_values, input_table,
                              mechanism_velocities)
from ..units import QUANTITIES, angle_power, quantity_of_text, registry, unit_factor


def _c_array(xs, fmt="{!r}") -> str:
    return ", ".join(fmt.format(float(x)) for x in xs) or "0.0"


INTERFACES = {"me": "model exchange", "cs": "co-simulation"}


def export_fmu(model, values: dict, path: Path, compiler: str = "cc", interfaces=("me", "cs")) -> dict:
    """Write the FMU, with a binary per interface asked for ("me", "cs"); returns what it holds."""
    spec = model.spec
    if not spec.outputs and not spec.inputs:
        raise HydroError("an FMU needs declared inputs or outputs; the circuit declares neither (add an "
                         "outputs: section)", spec.source.where(("outputs",)))
    cc = shutil.which(compiler)
    if cc is None:
        raise HydroError(f"hydro export --fmu compiles C: no C compiler '{compiler}' found (apt install gcc)")
    th = model.theta(values)
    tab = input_table(model, th, None)
    x0 = initial_state(model, th, tab, model.integrator(True))
    ident = "hydro_" + spec.name
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"hydro:{spec.name}:{th.tobytes().hex()}")) + "}"
    params = _fmu_params(model, values)
    start, computed = _start_code(model)
    held = _held(model)
    fields = _wrapper_fields(model, th, x0, guid, params, held, start)
    sources = {}
    if "me" in interfaces:
        sources[ident] = _me_source(model, fields)
    if "cs" in interfaces:
        sources[ident + "_cs"] = _cs_source(model, fields)
    xml = _model_description(model, ident, guid, x0, th, params, set(held[0]) | computed, interfaces)
    with tempfile.TemporaryDirectory() as tmp:
        libs = {name: _compile(cc, Path(tmp), name, text) for name, text in sources.items()}
        path.parent.mkdir(parents=True, exist_ok=True)
        part = path.with_name(path.name + ".tmp")
        with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", xml)
            for name, (src, lib) in libs.items():
                z.write(lib, f"binaries/linux64/{name}.so")
                z.write(src, f"sources/{name}.c")
        part.replace(path)
    kinds = " and ".join(INTERFACES[k] for k in ("me", "cs") if k in interfaces)
    return {"fmu": str(path), "model_identifier": ident, "guid": guid, "states": model.n_states,
            "parameters": [n for n, _ in params], "inputs": list(spec.inputs), "outputs": list(spec.outputs),
            "interfaces": [k for k in ("me", "cs") if k in interfaces],
            "kind": f"FMI 2.0 {kinds}, self-contained (linux64)"}


def _wrapper_fields(model, th, x0, guid, params, held, start) -> dict:
    """The fields of fmi2/wrapper.c, but for the interface's own parts."""
    lay, spec = model.layout, model.spec
    slots, starts = [], [0]
    for _, targets in params:
        slots += targets
        starts.append(len(slots))
    outs = [lay.state_index[s.ref] if s.ref in lay.state_index else -1 - lay.records.index(s.ref)
            for s in spec.outputs.values()]
    nominal = [max(abs(v), t) for v, t in zip(x0, lay.typical)]
    opt = SolverOptions()
    hold_arrays = (f"#define NHOLD {len(held[0])}\n"
                   f"static const long HOLD[{max(1, len(held[0]))}] = {{{', '.join(map(str, held[0])) or '0'}}};\n"
                   f"static const long ACC[{max(1, len(held[1]))}] = {{{', '.join(map(str, held[1])) or '0'}}};")
    return dict(hold=hold_arrays, nx=model.n_states, nth=len(th), nrec=max(1, len(lay.records)),
                nu=len(spec.inputs), nout=len(outs), th0=_c_array(th), x0=_c_array(x0), guid=guid,
                outs=", ".join(str(o) for o in outs) or "0", start="\n".join(start[1]) or "    (void)m;",
                start_fns=start[0],
                param_slots=(f"#define NPAR {len(params)}\n"
                             f"#define RTOL {opt.rtol!r}\n#define H_MAX {opt.h_max!r}\n"
                             f"static const long PSLOT[{max(1, len(slots))}] = {{{', '.join(map(str, slots)) or '0'}}};\n"
                             f"static const long PSTART[{len(starts)}] = {{{', '.join(map(str, starts))}}};\n"
                             f"static const double NOMINAL[{max(1, len(nominal))}] = {{{_c_array(nominal)}}};"))


# The FMU's C glue is C, in fmi2/ beside the FMI headers: wrapper.c (what both interfaces share),
# me_part.c and cs_part.c, each field to fill written between at signs
GLUE = Path(__file__).with_name("fmi2")


def glue(name: str, **fields) -> str:
    """The C file fmi2/NAME with its fields filled; a field left unfilled is an error, never C."""
    text = (GLUE / name).read_text()
    for key, value in fields.items():
        text = text.replace(f"@{key}@", str(value))
    left = sorted(set(re.findall(r"@[A-Za-z_][A-Za-z_0-9]*@", text)))
    if left:
        raise RuntimeError(f"fmi2/{name}: {', '.join(left)} not filled")
    return text


def _fill(model_c: str, fields: dict, **interface) -> str:
    f = dict(fields)
    fns = f.pop("start_fns")
    return glue("wrapper.c", model=model_c, start_kernels=translate_functions(fns, model_c) if fns else "", **f,
                **interface)


def _me_source(model, fields) -> str:
    """The model-exchange binary's C: the rhs with the host's inputs, and fmi2/me_part.c."""
    return _fill(translate(model.source), fields, fmi_type="fmi2ModelExchange", interface=glue("me_part.c"),
                 rhs_call="k_rhs(m->t, m->x, m->th, tab0, 1, m->dx, m->rec, m->u);")


def _cs_source(model, fields) -> str:
    """The co-simulation binary's C: hydro's own simulation library (csolver.c_source: the rhs
    reading its inputs from a table, and RODAS4), and fmi2/cs_part.c around it."""
    lay = model.layout
    part = glue("cs_part.c", ATOL_VALUES="{" + _c_array(lay.atol) + "}", TYP_VALUES="{" + _c_array(lay.typical) + "}")
    return _fill(c_source(model.source, model.n_states, len(lay.records)), fields, fmi_type="fmi2CoSimulation",
                 interface=part, rhs_call="for (int k = 0; k < NU; k++) m->tab[2 + k] = m->u[k];\n"
                                          "    k_rhs(m->t, m->x, m->th, m->tab, 1, m->dx, m->rec);")


def _compile(cc: str, folder: Path, name: str, text: str) -> tuple[Path, Path]:
    src, lib = folder / f"{name}.c", folder / f"{name}.so"
    src.write_text(text)
    r = subprocess.run([cc, *FLAGS, f"-I{_fmi_headers()}", str(src), "-o", str(lib), "-lm"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise HydroError(f"the C compiler failed on the translated circuit: {r.stderr.strip()[:400]}")
    return src, lib


def initial_rules(comp) -> dict[str, float | str | tuple]:
    """A component's initial state as code that runs where Python does not (the FMU, from the
    host's parameters): per state a number (a constant), a parameter's name (its value), or
    (kernel, parameter names) for kernel(*values). Its own hook `initial_kernels()` where it has
    one; else read from its initial() itself: a state it sets to a parameter's value is that
    parameter, a number a constant. A component whose initial() computes (the boom's angle from
    its stroke) declares initial_kernels, with a kernel C can be made of."""
    own = hook(comp, "initial_kernels")
    if own is not None:
        return own()
    try:
        start = initial_values(comp, _Named)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{comp.type}.initial() computes: declare initial_kernels()") from exc
    out = {}
    for k, v in start.items():
        if not isinstance(v, (_Named, int, float)):
            raise TypeError(f"{comp.type}.initial() computes '{k}': declare initial_kernels()")
        out[k] = v.name if isinstance(v, _Named) else float(v)
    return out


class _Named:
    """A parameter's name where initial_rules reads initial(): `_Named("initial_stroke")`
    is what initial() returns for a state it starts at that parameter's value; arithmetic on it
    fails, which says that initial() computes."""

    def __init__(self, name: str):
        self.name = name


def _start_code(model) -> tuple[tuple[list, list[str]], set[int]]:
    """((kernels, C lines), states they set): each component's initial_kernels as C assignments
    from the parameters the host set; a constant stays in the exported start values."""
    lay = model.layout
    fns, lines, computed = [], [], set()
    for comp in model.spec.components.values():
        th = lambda name, c=comp.name: f"m->th[{lay.param_index[f'{c}.{name}']}]"  # noqa: E731
        for state, rule in initial_rules(comp).items():
            if isinstance(rule, float):
                continue
            i = lay.state_index[f"{comp.name}.{state}"]
            if isinstance(rule, str):
                expr = th(rule)
            else:
                fn, names = rule
                fns.append(fn)
                expr = f"k_{fn.__name__}({', '.join(th(n) for n in names)})"
            lines.append(f"    m->x[{i}] = {expr};")
            computed.add(i)
    return (fns, lines), computed


def _held(model) -> tuple[list[int], list[int]]:
    """(held nets' pressure states, mechanisms' velocity states) of `initial: hold`, as simulate.py's
    initial_state finds them; ([], []) without a hold."""
    lay, spec = model.layout, model.spec
    hold = [lay.state_index[f"{net}.p"] for net, v in spec.sections.get("initial", {}).items() if v == "hold"]
    if not hold:
        return [], []
    return hold, mechanism_velocities(model)


def _fmi_headers() -> Path:
    """The FMI 2.0 headers, shipped with hydro (hydrolib/results/fmi2/, the standard's 2-clause BSD files as
    the Modelica Association publishes them): export needs a C compiler and nothing else."""
    return Path(__file__).parent / "fmi2"


def _fmu_params(model, values) -> list[tuple[str, list[int]]]:
    """(FMU parameter name, theta slots): circuit parameters, then every component parameter not
    bound to one (a bound one is set through its circuit parameter), and per declared input a switch
    `NAME.from_input` (1: the FMU input drives it, 0: the circuit's own signal, as in hydro simulate)."""
    lay, spec = model.layout, model.spec
    out, bound = [], set()
    for name in spec.parameters:
        targets = [lay.param_index[q] for q in lay.bindings.get(name, [])]
        if targets and not spec.fixed_at_compile(name):
            out.append((name, targets))
        bound |= set(targets)
    # a structural parameter (a line's segments) is not the host's to set: the FMU is compiled
    # with it; export again with --set for another value
    for q, i in lay.param_index.items():
        if i not in bound and not q.endswith(".on") and not q.startswith("input.") and not spec.fixed_at_compile(q):
            out.append((q, [i]))
    for name, (_, flag) in lay.inputs.items():   # 1: the host drives it; 0 (default): the circuit does
        out.append((f"{name}.from_input", [flag]))
    return out


_BASE = {"[mass]": "kg", "[length]": "m", "[time]": "s", "[current]": "A", "[temperature]": "K",
         "[substance]": "mol", "[luminosity]": "cd"}


class _Units:
    """The FMU's UnitDefinitions: every SI unit a variable uses, with its SI base exponents where
    they are whole (a flow coefficient's Pa^0.5 has none to give) and the display units the
    circuit's outputs are declared in (bar, l/min, mm)."""

    def __init__(self):
        self.units: dict[str, dict] = {}

    def of(self, quantity: str, per_second: bool = False) -> str:
        """The unit attribute of a variable of this quantity ('' for a number without unit)."""
        si = "" if quantity == "any" else QUANTITIES[quantity][0]
        if not si and not per_second:
            return ""
        name = _per_second(si) if per_second else si
        self.units.setdefault(name, {"base": _base_exponents(name), "display": {}})
        return name

    def one(self) -> str:
        """The unit of a pure number, '1' (an output that is a fraction, a valve opening)."""
        self.units.setdefault("1", {"base": {}, "display": {}})
        return "1"

    def display(self, unit: str, shown: str) -> str:
        """A display unit of `unit` (the output's declared unit), '' where it is the unit itself."""
        if not unit or unit == "1" or shown in ("", "-", unit):
            return ""
        self.units[unit]["display"][shown] = 1.0 / unit_factor(shown)
        return shown

    def xml(self) -> str:
        rows = []
        for name, u in self.units.items():
            base = "".join(f' {k}="{v}"' for k, v in u["base"].items()) if u["base"] is not None else None
            inner = (f"<BaseUnit{base}/>" if base is not None else "") + "".join(
                f'<DisplayUnit name="{escape(d)}" factor="{f!r}"/>' for d, f in u["display"].items())
            rows.append(f'<Unit name="{escape(name)}">{inner}</Unit>')
        return f"<UnitDefinitions>{''.join(rows)}</UnitDefinitions>\n" if rows else ""


def _per_second(si: str) -> str:
    """The unit of a derivative: Pa -> Pa/s, m/s -> m/s^2, m*s -> m, '' -> 1/s."""
    if not si:
        return "1/s"
    if si.endswith("*s"):
        return si[:-2]
    return f"{si}^2" if si.endswith("/s") else f"{si}/s"


def _base_exponents(unit: str) -> dict | None:
    """{kg: 1, m: -1, s: -2} for 'Pa'; None if an exponent is not whole (FMI's are integers)."""
    dims = dict(registry().Quantity(1.0, unit).dimensionality)
    out = {_BASE[d]: float(e) for d, e in dims.items() if d in _BASE}
    angle = angle_power(f"1 {unit}")
    if angle:
        out["rad"] = angle
    if any(e != int(e) for e in out.values()):
        return None
    return {k: int(e) for k, e in out.items() if e}


def _model_description(model, ident, guid, x0, th, params, held=frozenset(), interfaces=("me",)) -> str:
    spec, lay = model.spec, model.layout
    units = _Units()
    rows, n = [], model.n_states

    def real(unit: str, extra: str = "", shown: str = "") -> str:
        attrs = (f' unit="{escape(unit)}"' if unit else "") + (f' displayUnit="{escape(shown)}"' if shown else "")
        return f"<Real{attrs}{extra}/>"

    for i, s in enumerate(lay.states):   # a held net's pressure: computed from the host's parameters
        rows.append(f'<ScalarVariable name="{escape(s)}" valueReference="{i}" causality="local" variability="continuous" '
                    f'initial="{"approx" if i in held else "exact"}">{real(units.of(lay.state_quantity[i]), f" start={chr(34)}{float(x0[i])!r}{chr(34)}")}'
                    '</ScalarVariable>')
    for i, s in enumerate(lay.states):
        rows.append(f'<ScalarVariable name="der({escape(s)})" valueReference="{n + i}" causality="local" '
                    f'variability="continuous" initial="calculated">'
                    f'{real(units.of(lay.state_quantity[i], per_second=True), f" derivative={chr(34)}{i + 1}{chr(34)}")}'
                    '</ScalarVariable>')
    vr = 2 * n
    out_index = []
    for name, sig in spec.outputs.items():
        out_index.append(len(rows) + 1)
        unit = units.of(signal_quantity(model, sig.ref)) or units.one()   # every output says its unit
        rows.append(f'<ScalarVariable name="{escape(name)}" valueReference="{vr}" causality="output" '
                    f'variability="continuous" initial="calculated">{real(unit, "", units.display(unit, sig.unit))}'
                    '</ScalarVariable>')
        vr += 1
    for name, sig in spec.inputs.items():
        unit = units.of(_input_quantity(sig.unit))
        rows.append(f'<ScalarVariable name="{escape(name)}" valueReference="{vr}" causality="input" '
                    f'variability="continuous">{real(unit, " start=" + chr(34) + "0.0" + chr(34), units.display(unit, sig.unit))}'
                    '</ScalarVariable>')
        vr += 1
    for name, targets in params:
        rows.append(f'<ScalarVariable name="{escape(name)}" valueReference="{vr}" causality="parameter" '
                    f'variability="tunable">{real(units.of(_param_quantity(model, name)), f" start={chr(34)}{float(th[targets[0]])!r}{chr(34)}")}'
                    '</ScalarVariable>')
        vr += 1
    der = [n + i + 1 for i in range(n)]
    structure = "".join(f"<{tag}>{''.join(f'<Unknown index={chr(34)}{k}{chr(34)}/>' for k in idx)}</{tag}>"
                        for tag, idx in (("Outputs", out_index), ("Derivatives", der),
                                         # FMI 2.0: every output and derivative that initialisation computes
                                         ("InitialUnknowns", sorted(out_index + der + [i + 1 for i in held]))) if idx)
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<fmiModelDescription fmiVersion="2.0" '
            f'modelName="{escape(spec.name)}" guid="{guid}" generationTool="hydro" numberOfEventIndicators="0">\n'
            f'{_interfaces_xml(model, ident, interfaces)}{units.xml()}'
            # the circuit's own run length, at hydro's tolerance: what a host runs by default
            f'<DefaultExperiment startTime="0.0" stopTime="{default_t_end(model)!r}" tolerance="{SolverOptions().rtol!r}"/>\n'
            '<ModelVariables>\n' + "\n".join(rows) +
            f'\n</ModelVariables>\n<ModelStructure>{structure}</ModelStructure>\n</fmiModelDescription>\n')


def _input_quantity(unit: str) -> str:
    """The quantity of an input by its declared unit (the FMU takes it in SI)."""
    if unit in ("", "-"):
        return "dimensionless"
    try:
        return quantity_of_text(f"1 {unit}") or "dimensionless"
    except Exception:  # noqa: BLE001 - checked where the circuit was loaded
        return "dimensionless"


def _param_quantity(model, name: str) -> str:
    """A parameter's quantity: a circuit parameter's, a component parameter's, or a switch's."""
    if name in model.spec.parameters:
        return model.spec.parameters[name].quantity
    if name.endswith(".from_input"):
        return "dimensionless"
    p = model.layout.params.get(name)
    return p.quantity if p is not None else "dimensionless"


def _interfaces_xml(model, ident, interfaces) -> str:
    """<ModelExchange> and <CoSimulation> (its binary named ident_cs)."""
    out = f'<ModelExchange modelIdentifier="{ident}"/>\n' if "me" in interfaces else ""
    if "cs" in interfaces:
        out += (f'<CoSimulation modelIdentifier="{ident}_cs" canHandleVariableCommunicationStepSize="true" '
                'canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" '
                'canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" '
                'canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>\n')
    return out
