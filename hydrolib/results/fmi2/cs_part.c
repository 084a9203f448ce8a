/* Co-simulation: hydro's own RODAS4 integrates each communication step (results/fmu.py fills the
   states' absolute tolerances and typical sizes between at signs). */
static const double ATOL[NX > 0 ? NX : 1] = @ATOL_VALUES@;
static const double TYP[NX > 0 ? NX : 1] = @TYP_VALUES@;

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
