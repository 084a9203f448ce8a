/* The FMI 2.0 functions both interfaces share, for hydro export --fmu. results/fmu.py fills each
   field written between at signs: the circuit's translated C, its sizes, how its rhs is called,
   and the interface's own part (me_part.c or cs_part.c). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

#define NX @nx@
#define NTH @nth@
#define NREC @nrec@
#define NU @nu@
#define NOUT @nout@

@model@

@start_kernels@
static const double TH0[NTH] = {@th0@};
static const double X0[NX > 0 ? NX : 1] = {@x0@};
/* per FMU parameter: its theta slots (a $parameter binds several) */
@param_slots@
/* per output: state index (>= 0) or record index (-1 - k) */
static const long OUT[NOUT > 0 ? NOUT : 1] = {@outs@};

typedef struct {
    double t, x[NX > 0 ? NX : 1], dx[NX > 0 ? NX : 1], th[NTH], u[NU > 0 ? NU : 1], rec[NREC > 0 ? NREC : 1];
    double p[NPAR > 0 ? NPAR : 1];
    double tab[NU + 2], h_last, rtol;   /* co-simulation: the inputs as a one-sample table, the last step */
    fmi2CallbackFunctions cb;
    char name[64];
    int fresh;
} Model;

static double tab0[1] = {0.0};

static void evaluate(Model *m) {
    @rhs_call@
    m->fresh = 1;
}

/* the components' initial(), from the host's parameters (their initial_kernels) */
static void start_state(Model *m) {
@start@
}

/* initial: hold, with the host's parameters (simulate.py's _hold, the same steps): the pressures of
   the held nets that keep every mechanism at rest, linear in them, so two calls per net suffice */
@hold@
static int hold(Model *m) {
    if (NHOLD == 0) return 1;
    double r0[NHOLD > 0 ? NHOLD : 1], a[(NHOLD > 0 ? NHOLD : 1) * (NHOLD > 0 ? NHOLD : 1)];
    for (int j = 0; j < NHOLD; j++) m->x[HOLD[j]] = 1e6;
    evaluate(m);
    for (int k = 0; k < NHOLD; k++) r0[k] = m->dx[ACC[k]];
    for (int j = 0; j < NHOLD; j++) {
        m->x[HOLD[j]] = 1e6 + 1e5;
        evaluate(m);
        for (int k = 0; k < NHOLD; k++) a[k * NHOLD + j] = (m->dx[ACC[k]] - r0[k]) / 1e5;
        m->x[HOLD[j]] = 1e6;
    }
    for (int c = 0; c < NHOLD; c++) {          /* Gaussian elimination with partial pivoting */
        int piv = c;
        for (int k = c + 1; k < NHOLD; k++) if (fabs(a[k * NHOLD + c]) > fabs(a[piv * NHOLD + c])) piv = k;
        if (a[piv * NHOLD + c] == 0.0 || !isfinite(a[piv * NHOLD + c])) return 0;
        for (int j = 0; j < NHOLD; j++) { double t = a[c * NHOLD + j]; a[c * NHOLD + j] = a[piv * NHOLD + j]; a[piv * NHOLD + j] = t; }
        double t = r0[c]; r0[c] = r0[piv]; r0[piv] = t;
        for (int k = c + 1; k < NHOLD; k++) {
            const double f = a[k * NHOLD + c] / a[c * NHOLD + c];
            for (int j = c; j < NHOLD; j++) a[k * NHOLD + j] -= f * a[c * NHOLD + j];
            r0[k] -= f * r0[c];
        }
    }
    for (int c = NHOLD - 1; c >= 0; c--) {
        double acc = r0[c];
        for (int j = c + 1; j < NHOLD; j++) acc -= a[c * NHOLD + j] * r0[j];
        r0[c] = acc / a[c * NHOLD + c];
    }
    for (int j = 0; j < NHOLD; j++) m->x[HOLD[j]] = 1e6 - r0[j];
    m->fresh = 0;
    return 1;
}

static void say(Model *m, fmi2Status status, const char *text) {
    if (m->cb.logger) m->cb.logger(m->cb.componentEnvironment, m->name, status, "error", "%s", text);
}

/* value references: states 0..NX-1, derivatives NX..2NX-1, outputs, inputs, parameters */
#define VR_DER NX
#define VR_OUT (2 * NX)
#define VR_IN (VR_OUT + NOUT)
#define VR_PAR (VR_IN + NU)

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean l, size_t n, const fmi2String cat[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    if (type != @fmi_type@ || strcmp(guid, "@guid@") != 0) return NULL;
    Model *m = (Model *)calloc(1, sizeof(Model));
    if (!m) return NULL;
    m->cb = *cb;
    snprintf(m->name, sizeof(m->name), "%s", name ? name : "hydro");
    memcpy(m->th, TH0, sizeof(TH0));
    for (int i = 0; i < NX; i++) m->x[i] = X0[i];
    for (int i = 0; i < NPAR; i++) m->p[i] = TH0[PSLOT[PSTART[i]]];
    m->rtol = RTOL;
    return m;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real t0, fmi2Boolean stopDef,
                               fmi2Real stop) {
    Model *m = (Model *)c;
    m->t = t0;
    if (tolDef && tol > 0.0) m->rtol = tol;
    return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    start_state(m);
    m->fresh = 0;
    if (hold(m)) return fmi2OK;
    say(m, fmi2Error, "initial: hold found no pressures that keep the mechanisms at rest with these parameters");
    return fmi2Error;
}
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) {
    Model *m = (Model *)c;
    memcpy(m->th, TH0, sizeof(TH0));
    for (int i = 0; i < NX; i++) m->x[i] = X0[i];
    for (int i = 0; i < NPAR; i++) m->p[i] = TH0[PSLOT[PSTART[i]]];
    m->rtol = RTOL;
    m->h_last = 0.0;
    m->fresh = 0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Model *m = (Model *)c;
    if (!m->fresh) evaluate(m);
    for (size_t i = 0; i < n; i++) {
        fmi2ValueReference r = vr[i];
        if (r < VR_DER) value[i] = m->x[r];
        else if (r < VR_OUT) value[i] = m->dx[r - VR_DER];
        else if (r < VR_IN) { long k = OUT[r - VR_OUT]; value[i] = k >= 0 ? m->x[k] : m->rec[-1 - k]; }
        else if (r < VR_PAR) value[i] = m->u[r - VR_IN];
        else if (r < VR_PAR + NPAR) value[i] = m->p[r - VR_PAR];
        else return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Model *m = (Model *)c;
    for (size_t i = 0; i < n; i++) {
        fmi2ValueReference r = vr[i];
        if (r < VR_DER) m->x[r] = value[i];
        else if (r >= VR_IN && r < VR_PAR) m->u[r - VR_IN] = value[i];
        else if (r >= VR_PAR && r < VR_PAR + NPAR) {
            long k = r - VR_PAR;
            m->p[k] = value[i];
            for (long j = PSTART[k]; j < PSTART[k + 1]; j++) m->th[PSLOT[j]] = value[i];
        } else return fmi2Error;
    }
    m->fresh = 0;
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) { return fmi2Error; }
@interface@
