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

# The FMI functions both interfaces share ({rhs_call}: how the circuit's rhs is called, with the
# host's input values in u, or in a one-sample input table for the integrator's rhs).
WRAPPER = r"""
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

#define NX {nx}
#define NTH {nth}
#define NREC {nrec}
#define NU {nu}
#define NOUT {nout}

{model}

{start_kernels}
static const double TH0[NTH] = {{{th0}}};
static const double X0[NX > 0 ? NX : 1] = {{{x0}}};
/* per FMU parameter: its theta slots (a $parameter binds several) */
{param_slots}
/* per output: state index (>= 0) or record index (-1 - k) */
static const long OUT[NOUT > 0 ? NOUT : 1] = {{{outs}}};

typedef struct {{
    double t, x[NX > 0 ? NX : 1], dx[NX > 0 ? NX : 1], th[NTH], u[NU > 0 ? NU : 1], rec[NREC > 0 ? NREC : 1];
    double p[NPAR > 0 ? NPAR : 1];
    double tab[NU + 2], h_last, rtol;   /* co-simulation: the inputs as a one-sample table, the last step */
    fmi2CallbackFunctions cb;
    char name[64];
    int fresh;
}} Model;

static double tab0[1] = {{0.0}};

static void evaluate(Model *m) {{
    {rhs_call}
    m->fresh = 1;
}}

/* the components' initial(), from the host's parameters (their initial_kernels) */
static void start_state(Model *m) {{
{start}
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

static void say(Model *m, fmi2Status status, const char *text) {{
    if (m->cb.logger) m->cb.logger(m->cb.componentEnvironment, m->name, status, "error", "%s", text);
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
    if (type != {fmi_type} || strcmp(guid, "{guid}") != 0) return NULL;
    Model *m = (Model *)calloc(1, sizeof(Model));
    if (!m) return NULL;
    m->cb = *cb;
    snprintf(m->name, sizeof(m->name), "%s", name ? name : "hydro");
    memcpy(m->th, TH0, sizeof(TH0));
    for (int i = 0; i < NX; i++) m->x[i] = X0[i];
    for (int i = 0; i < NPAR; i++) m->p[i] = TH0[PSLOT[PSTART[i]]];
    m->rtol = RTOL;
    return m;
}}
void fmi2FreeInstance(fmi2Component c) {{ free(c); }}
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real t0, fmi2Boolean stopDef,
                               fmi2Real stop) {{
    Model *m = (Model *)c;
    m->t = t0;
    if (tolDef && tol > 0.0) m->rtol = tol;
    return fmi2OK;
}}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) {{ return fmi2OK; }}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {{
    Model *m = (Model *)c;
    start_state(m);
    m->fresh = 0;
    if (hold(m)) return fmi2OK;
    say(m, fmi2Error, "initial: hold found no pressures that keep the mechanisms at rest with these parameters");
    return fmi2Error;
}}
fmi2Status fmi2Terminate(fmi2Component c) {{ return fmi2OK; }}
fmi2Status fmi2Reset(fmi2Component c) {{
    Model *m = (Model *)c;
    memcpy(m->th, TH0, sizeof(TH0));
    for (int i = 0; i < NX; i++) m->x[i] = X0[i];
    for (int i = 0; i < NPAR; i++) m->p[i] = TH0[PSLOT[PSTART[i]]];
    m->rtol = RTOL;
    m->h_last = 0.0;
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
{interface}
"""

# Model exchange: the host integrates; the rhs takes the host's inputs directly.
ME_PART = r"""
fmi2Status fmi2EnterEventMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *e) {
    e->newDiscreteStatesNeeded = fmi2False; e->terminateSimulation = fmi2False;
    e->nominalsOfContinuousStatesChanged = fmi2False; e->valuesOfContinuousStatesChanged = fmi2False;
    e->nextEventTimeDefined = fmi2False; e->nextEventTime = 0.0;
    return fmi2OK;
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSet, fmi2Boolean *enter, fmi2Boolean *term) {
    *enter = fmi2False; *term = fmi2False; return fmi2OK;
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { ((Model *)c)->t = t; ((Model *)c)->fresh = 0; return fmi2OK; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    Model *m = (Model *)c;
    for (size_t i = 0; i < n; i++) m->x[i] = x[i];
    m->fresh = 0;
    return fmi2OK;
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    Model *m = (Model *)c;
    evaluate(m);
    for (size_t i = 0; i < n; i++) dx[i] = m->dx[i];
    return fmi2OK;
}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) { return fmi2OK; }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    Model *m = (Model *)c;
    for (size_t i = 0; i < n; i++) x[i] = m->x[i];
    return fmi2OK;
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    for (size_t i = 0; i < n; i++) x[i] = NOMINAL[i];
    return fmi2OK;
}

/* for tests: the translated right-hand side itself */
void hydro_rhs(double t, const double *y, const double *th, double *dy, double *rec, const double *u) {
    k_rhs(t, y, th, tab0, 1, dy, rec, u);
}
"""

# Co-simulation: hydro's RODAS4 (solve/rodas.py in C, as hydro simulate runs it) integrates each
# communication step with its own variable steps, the inputs held over the step (FMI 2.0's
# default), a new Jacobian at every step's start, so an input's jump at a boundary is an event.
CS_PART = r"""
static const double ATOL[NX > 0 ? NX : 1] = {ATOL_VALUES};
static const double TYP[NX > 0 ? NX : 1] = {TYP_VALUES};

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Model *m = (Model *)c;
    if (h < 0.0) { say(m, fmi2Error, "a communication step must not be negative"); return fmi2Error; }
    if (h == 0.0 || NX == 0) { m->t = t + h; m->fresh = 0; return fmi2OK; }
    double t_out[2] = {t, t + h}, y0[NX > 0 ? NX : 1], y_out[2 * (NX > 0 ? NX : 1)], y_last[NX > 0 ? NX : 1];
    double stats[6] = {0.0, 0.0, 0.0, 0.0, 0.0, m->h_last};
    for (int i = 0; i < NX; i++) y0[i] = m->x[i];
    for (int k = 0; k < NU; k++) m->tab[2 + k] = m->u[k];
    const long status = hydro_integrate(y0, m->th, m->tab, 1, t_out, 2, m->rtol, ATOL, TYP, H_MAX, 2000000,
                                        y_out, stats, y_last);
    if (status != 0) {
        char text[200];
        static const char *why[] = {"", "the step size fell below 1e-13 s", "the iteration matrix is singular",
                                    "the step limit was reached"};
        snprintf(text, sizeof(text), "RODAS4 failed at t = %.6g s: %s", stats[4], why[status > 0 && status < 4 ? status : 0]);
        say(m, fmi2Error, text);
        return fmi2Error;
    }
    for (int i = 0; i < NX; i++) m->x[i] = y_last[i];
    m->t = t + h;
    m->h_last = stats[5];
    m->fresh = 0;
    return fmi2OK;
}
fmi2Status fmi2CancelStep(fmi2Component c) { return fmi2Error; }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real value[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    if (s == fmi2LastSuccessfulTime) { *v = ((Model *)c)->t; return fmi2OK; }
    return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) { return fmi2Discard; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { return fmi2Discard; }
"""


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
    """What WRAPPER.format takes, but for the interface's own parts."""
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


def _fill(model_c: str, fields: dict, **interface) -> str:
    f = dict(fields)
    fns = f.pop("start_fns")
    return WRAPPER.format(model=model_c, start_kernels=translate_functions(fns, model_c) if fns else "", **f,
                          **interface)


def _me_source(model, fields) -> str:
    """The model-exchange binary's C: the rhs with the host's inputs, and ME_PART."""
    return _fill(translate(model.source), fields, fmi_type="fmi2ModelExchange", interface=ME_PART,
                 rhs_call="k_rhs(m->t, m->x, m->th, tab0, 1, m->dx, m->rec, m->u);")


def _cs_source(model, fields) -> str:
    """The co-simulation binary's C: hydro's own simulation library (csolver.c_source: the rhs
    reading its inputs from a table, and RODAS4), and CS_PART around it."""
    lay = model.layout
    part = CS_PART.replace("{ATOL_VALUES}", "{" + _c_array(lay.atol) + "}").replace(
        "{TYP_VALUES}", "{" + _c_array(lay.typical) + "}")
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
