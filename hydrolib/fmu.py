"""`hydro export --fmu`: a self-contained FMI 2.0 Model Exchange FMU of a compiled circuit.

The right-hand side and its kernels are translated to C (ctranslate.py) and compiled with the
system's C compiler into the FMU's binary, with a small FMI wrapper: the host's solver integrates
the states; hydro is not needed where the FMU runs. Circuit parameters ($parameters) and every
component parameter (`cbv.crack_pressure`) are FMU parameters by their names; declared outputs are
outputs and declared inputs are inputs, by their names. The start values of the states are the
circuit's rest state (its `initial:` section, `hold` solved) for the parameter values exported;
a host that changes a parameter the rest state depends on (the load) should export again.
"""
from __future__ import annotations

import shutil
import subprocess
import tempfile
import uuid
import zipfile
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np

from .ctranslate import translate
from .errors import HydroError
from .results import signal_quantity
from .simulate import initial_state, input_table, mechanism_velocities
from .units import QUANTITIES, angle_power, quantity_of_text, registry, unit_factor

WRAPPER = r"""
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

#define NX {nx}
#define NTH {nth}
#define NREC {nrec}
#define NU {nu}
#define NOUT {nout}

{model}

static const double TH0[NTH] = {{{th0}}};
static const double X0[NX > 0 ? NX : 1] = {{{x0}}};
/* per FMU parameter: its theta slots (a $parameter binds several) */
{param_slots}
/* per output: state index (>= 0) or record index (-1 - k) */
static const long OUT[NOUT > 0 ? NOUT : 1] = {{{outs}}};

typedef struct {{
    double t, x[NX > 0 ? NX : 1], dx[NX > 0 ? NX : 1], th[NTH], u[NU > 0 ? NU : 1], rec[NREC > 0 ? NREC : 1];
    double p[NPAR > 0 ? NPAR : 1];
    fmi2CallbackFunctions cb;
    int fresh;
}} Model;

static double tab0[1] = {{0.0}};

static void evaluate(Model *m) {{
    k_rhs(m->t, m->x, m->th, tab0, 1, m->dx, m->rec, m->u);
    m->fresh = 1;
}}

/* initial: hold, with the host's parameters (simulate.py's _hold, the same steps): the pressures of
   the held nets that keep every mechanism at rest, linear in them, so two calls per net suffice */
{hold}
static int hold(Model *m) {{
    if (NHOLD == 0) return 1;
    double r0[NHOLD > 0 ? NHOLD : 1], a[(NHOLD > 0 ? NHOLD : 1) * (NHOLD > 0 ? NHOLD : 1)];
    for (int j = 0; j < NHOLD; j++) m->x[HOLD[j]] = 1e6;
    evaluate(m);
    for (int k = 0; k < NHOLD; k++) r0[k] = m->dx[ACC[k]];
    for (int j = 0; j < NHOLD; j++) {{
        m->x[HOLD[j]] = 1e6 + 1e5;
        evaluate(m);
        for (int k = 0; k < NHOLD; k++) a[k * NHOLD + j] = (m->dx[ACC[k]] - r0[k]) / 1e5;
        m->x[HOLD[j]] = 1e6;
    }}
    for (int c = 0; c < NHOLD; c++) {{          /* Gaussian elimination with partial pivoting */
        int piv = c;
        for (int k = c + 1; k < NHOLD; k++) if (fabs(a[k * NHOLD + c]) > fabs(a[piv * NHOLD + c])) piv = k;
        if (a[piv * NHOLD + c] == 0.0 || !isfinite(a[piv * NHOLD + c])) return 0;
        for (int j = 0; j < NHOLD; j++) {{ double t = a[c * NHOLD + j]; a[c * NHOLD + j] = a[piv * NHOLD + j]; a[piv * NHOLD + j] = t; }}
        double t = r0[c]; r0[c] = r0[piv]; r0[piv] = t;
        for (int k = c + 1; k < NHOLD; k++) {{
            const double f = a[k * NHOLD + c] / a[c * NHOLD + c];
            for (int j = c; j < NHOLD; j++) a[k * NHOLD + j] -= f * a[c * NHOLD + j];
            r0[k] -= f * r0[c];
        }}
    }}
    for (int c = NHOLD - 1; c >= 0; c--) {{
        double acc = r0[c];
        for (int j = c + 1; j < NHOLD; j++) acc -= a[c * NHOLD + j] * r0[j];
        r0[c] = acc / a[c * NHOLD + c];
    }}
    for (int j = 0; j < NHOLD; j++) m->x[HOLD[j]] = 1e6 - r0[j];
    m->fresh = 0;
    return 1;
}}

/* value references: states 0..NX-1, derivatives NX..2NX-1, outputs, inputs, parameters */
#define VR_DER NX
#define VR_OUT (2 * NX)
#define VR_IN (VR_OUT + NOUT)
#define VR_PAR (VR_IN + NU)

const char *fmi2GetTypesPlatform(void) {{ return fmi2TypesPlatform; }}
const char *fmi2GetVersion(void) {{ return fmi2Version; }}
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean l, size_t n, const fmi2String cat[]) {{ return fmi2OK; }}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {{
    if (type != fmi2ModelExchange || strcmp(guid, "{guid}") != 0) return NULL;
    Model *m = (Model *)calloc(1, sizeof(Model));
    if (!m) return NULL;
    m->cb = *cb;
    memcpy(m->th, TH0, sizeof(TH0));
    for (int i = 0; i < NX; i++) m->x[i] = X0[i];
    for (int i = 0; i < NPAR; i++) m->p[i] = TH0[PSLOT[PSTART[i]]];
    return m;
}}
void fmi2FreeInstance(fmi2Component c) {{ free(c); }}
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real t0, fmi2Boolean stopDef,
                               fmi2Real stop) {{ ((Model *)c)->t = t0; return fmi2OK; }}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) {{ return fmi2OK; }}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {{
    Model *m = (Model *)c;
    m->fresh = 0;
    return hold(m) ? fmi2OK : fmi2Error;
}}
fmi2Status fmi2Terminate(fmi2Component c) {{ return fmi2OK; }}
fmi2Status fmi2Reset(fmi2Component c) {{
    Model *m = (Model *)c;
    memcpy(m->th, TH0, sizeof(TH0));
    for (int i = 0; i < NX; i++) m->x[i] = X0[i];
    m->fresh = 0;
    return fmi2OK;
}}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {{
    Model *m = (Model *)c;
    if (!m->fresh) evaluate(m);
    for (size_t i = 0; i < n; i++) {{
        fmi2ValueReference r = vr[i];
        if (r < VR_DER) value[i] = m->x[r];
        else if (r < VR_OUT) value[i] = m->dx[r - VR_DER];
        else if (r < VR_IN) {{ long k = OUT[r - VR_OUT]; value[i] = k >= 0 ? m->x[k] : m->rec[-1 - k]; }}
        else if (r < VR_PAR) value[i] = m->u[r - VR_IN];
        else if (r < VR_PAR + NPAR) value[i] = m->p[r - VR_PAR];
        else return fmi2Error;
    }}
    return fmi2OK;
}}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {{
    Model *m = (Model *)c;
    for (size_t i = 0; i < n; i++) {{
        fmi2ValueReference r = vr[i];
        if (r < VR_DER) m->x[r] = value[i];
        else if (r >= VR_IN && r < VR_PAR) m->u[r - VR_IN] = value[i];
        else if (r >= VR_PAR && r < VR_PAR + NPAR) {{
            long k = r - VR_PAR;
            m->p[k] = value[i];
            for (long j = PSTART[k]; j < PSTART[k + 1]; j++) m->th[PSLOT[j]] = value[i];
        }} else return fmi2Error;
    }}
    m->fresh = 0;
    return fmi2OK;
}}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {{ return n ? fmi2Error : fmi2OK; }}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {{ return n ? fmi2Error : fmi2OK; }}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {{ return n ? fmi2Error : fmi2OK; }}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {{ return n ? fmi2Error : fmi2OK; }}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {{ return n ? fmi2Error : fmi2OK; }}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {{ return n ? fmi2Error : fmi2OK; }}
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {{ return fmi2Error; }}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {{ return fmi2Error; }}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {{ return fmi2Error; }}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {{ return fmi2Error; }}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {{ return fmi2Error; }}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {{ return fmi2Error; }}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {{ return fmi2Error; }}

fmi2Status fmi2EnterEventMode(fmi2Component c) {{ return fmi2OK; }}
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *e) {{
    e->newDiscreteStatesNeeded = fmi2False; e->terminateSimulation = fmi2False;
    e->nominalsOfContinuousStatesChanged = fmi2False; e->valuesOfContinuousStatesChanged = fmi2False;
    e->nextEventTimeDefined = fmi2False; e->nextEventTime = 0.0;
    return fmi2OK;
}}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {{ return fmi2OK; }}
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSet, fmi2Boolean *enter, fmi2Boolean *term) {{
    *enter = fmi2False; *term = fmi2False; return fmi2OK;
}}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) {{ ((Model *)c)->t = t; ((Model *)c)->fresh = 0; return fmi2OK; }}
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {{
    Model *m = (Model *)c;
    for (size_t i = 0; i < n; i++) m->x[i] = x[i];
    m->fresh = 0;
    return fmi2OK;
}}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {{
    Model *m = (Model *)c;
    evaluate(m);
    for (size_t i = 0; i < n; i++) dx[i] = m->dx[i];
    return fmi2OK;
}}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {{ return fmi2OK; }}
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {{
    Model *m = (Model *)c;
    for (size_t i = 0; i < n; i++) x[i] = m->x[i];
    return fmi2OK;
}}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {{
    for (size_t i = 0; i < n; i++) x[i] = NOMINAL[i];
    return fmi2OK;
}}

/* for tests: the translated right-hand side itself */
void hydro_rhs(double t, const double *y, const double *th, double *dy, double *rec, const double *u) {{
    k_rhs(t, y, th, tab0, 1, dy, rec, u);
}}
"""


def _c_array(xs, fmt="{!r}") -> str:
    return ", ".join(fmt.format(float(x)) for x in xs) or "0.0"


def export_fmu(model, values: dict, path: Path, compiler: str = "cc") -> dict:
    """Write the FMU; returns what it holds (variables by causality)."""
    spec, lay = model.spec, model.layout
    if not spec.outputs and not spec.inputs:
        raise HydroError("an FMU needs declared inputs or outputs; the circuit declares neither (add an "
                         "outputs: section)", spec.source.where(("outputs",)))
    cc = shutil.which(compiler)
    if cc is None:
        raise HydroError(f"hydro export --fmu compiles C: no C compiler '{compiler}' found (apt install gcc)")
    headers = _fmi_headers()
    th = model.theta(values)
    tab = input_table(model, th, None)
    x0 = initial_state(model, th, tab, model.integrator(True))
    ident = "hydro_" + spec.name
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"hydro:{spec.name}:{th.tobytes().hex()}")) + "}"
    params = _fmu_params(model, values)
    slots, starts = [], [0]
    for _, targets in params:
        slots += targets
        starts.append(len(slots))
    outs = [lay.state_index[s.ref] if s.ref in lay.state_index else -1 - lay.records.index(s.ref)
            for s in spec.outputs.values()]
    nominal = [max(abs(v), t) for v, t in zip(x0, lay.typical)]
    held = _held(model)
    hold_arrays = (f"#define NHOLD {len(held[0])}\n"
                   f"static const long HOLD[{max(1, len(held[0]))}] = {{{', '.join(map(str, held[0])) or '0'}}};\n"
                   f"static const long ACC[{max(1, len(held[1]))}] = {{{', '.join(map(str, held[1])) or '0'}}};")
    c_src = WRAPPER.format(hold=hold_arrays,
        nx=model.n_states, nth=len(th), nrec=max(1, len(lay.records)), nu=len(spec.inputs), nout=len(outs),
        model=translate(model.source), th0=_c_array(th), x0=_c_array(x0), guid=guid,
        outs=", ".join(str(o) for o in outs) or "0",
        param_slots=(f"#define NPAR {len(params)}\n"
                     f"static const long PSLOT[{max(1, len(slots))}] = {{{', '.join(map(str, slots)) or '0'}}};\n"
                     f"static const long PSTART[{len(starts)}] = {{{', '.join(map(str, starts))}}};\n"
                     f"static const double NOMINAL[{max(1, len(nominal))}] = {{{_c_array(nominal)}}};"))
    xml = _model_description(model, ident, guid, x0, th, params, set(held[0]))
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / f"{ident}.c"
        src.write_text(c_src)
        lib = Path(tmp) / f"{ident}.so"
        r = subprocess.run([cc, "-shared", "-fPIC", "-O2", f"-I{headers}", str(src), "-o", str(lib), "-lm"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise HydroError(f"the C compiler failed on the translated circuit: {r.stderr.strip()[:400]}")
        path.parent.mkdir(parents=True, exist_ok=True)
        part = path.with_name(path.name + ".tmp")
        with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", xml)
            z.write(lib, f"binaries/linux64/{ident}.so")
            z.write(src, f"sources/{ident}.c")
        part.replace(path)
    return {"fmu": str(path), "model_identifier": ident, "guid": guid, "states": model.n_states,
            "parameters": [n for n, _ in params], "inputs": list(spec.inputs), "outputs": list(spec.outputs),
            "kind": "FMI 2.0 model exchange, self-contained (linux64)"}


def _held(model) -> tuple[list[int], list[int]]:
    """(held nets' pressure states, mechanisms' velocity states) of `initial: hold`, as simulate.py's
    initial_state finds them; ([], []) without a hold."""
    lay, spec = model.layout, model.spec
    hold = [lay.state_index[f"{net}.p"] for net, v in spec.sections.get("initial", {}).items() if v == "hold"]
    if not hold:
        return [], []
    return hold, mechanism_velocities(model)


def _fmi_headers() -> Path:
    """The FMI 2.0 headers, shipped with hydro (hydrolib/fmi2/, the standard's 2-clause BSD files as
    the Modelica Association publishes them): export needs a C compiler and nothing else."""
    return Path(__file__).parent / "fmi2"


def _fmu_params(model, values) -> list[tuple[str, list[int]]]:
    """(FMU parameter name, theta slots): circuit parameters, then every component parameter not
    bound to one (a bound one is set through its circuit parameter), and per declared input a switch
    `NAME.from_input` (1: the FMU input drives it, 0: the circuit's own signal, as in hydro simulate)."""
    lay = model.layout
    out, bound = [], set()
    for name in model.spec.parameters:
        targets = [lay.param_index[q] for q in lay.bindings.get(name, [])]
        if targets:
            out.append((name, targets))
            bound |= set(targets)
    for q, i in lay.param_index.items():
        if i not in bound and not q.endswith(".on") and not q.startswith("input."):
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


def _model_description(model, ident, guid, x0, th, params, held=frozenset()) -> str:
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
            f'<ModelExchange modelIdentifier="{ident}"/>\n{units.xml()}<ModelVariables>\n' + "\n".join(rows) +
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
