/* The C glue of the integrator: what rodas.py's `# --- Python only ---` part is in Python.
   No arithmetic of the method is here: the step, its controller, the Jacobian and the L U are
   rodas.py's text translated (ctranslate.translate_integrator into k_integrate_core and the
   functions it calls), so the two backends cannot drift.

   csolver.py puts before this text: <math.h>, NS (states), NR (records), the structure and
   tableau arrays, the circuit's kernels with k_rhs and k_deriv, and the integrator. */
#include <stdlib.h>

#define NSX (NS > 0 ? NS : 1)

/* Integrate from t_out[0] to t_out[n_out - 1] on buffers of its own; as rodas.py's integrate. */
long hydro_integrate(const double *y0, const double *th, const double *tab, long cols, const double *t_out,
                     long n_out, double rtol, const double *atol, const double *typ, double h_max, long max_steps,
                     double *y_out, double *stats, double *y_last) {
    double *work = malloc(sizeof(double) * (size_t)k_work_size());
    long *iwork = malloc(sizeof(long) * (size_t)k_iwork_size());
    unsigned char *bwork = malloc((size_t)k_bwork_size());
    const long status = k_integrate_core(y0, th, tab, cols, t_out, n_out, rtol, atol, typ, h_max, max_steps,
                                         y_out, stats, y_last, work, iwork, bwork);
    free(work);
    free(iwork);
    free(bwork);
    return status;
}

/* Every recorded quantity at the output times (one rhs call each). */
void hydro_observe(const double *t_out, long n_out, const double *y_out, const double *th, const double *tab,
                   long cols, double *rec_out) {
    double dy[NSX], rec[NR];
    for (long k = 0; k < n_out; k++) {
        k_rhs(t_out[k], y_out + k * NS, th, tab, cols, dy, rec);
        for (int i = 0; i < NR; i++) rec_out[k * NR + i] = rec[i];
    }
}

/* One lane of a batch (rodas.py's integrate_batch): runs lane, lane + lanes, ...
   in one call, so that a thread costs one hand-over a batch, not one a run. */
void hydro_integrate_lane(long lane, long lanes, long n_runs, const double *y0s, const double *ths, long n_th,
                          const double *tab, long cols, const double *t_out, long n_out, double rtol,
                          const double *atol, const double *typ, double h_max, long max_steps, double *y_outs,
                          double *stats, double *y_lasts, double *status) {
    for (long b = lane; b < n_runs; b += lanes)
        status[b] = (double)hydro_integrate(y0s + b * NS, ths + b * n_th, tab, cols, t_out, n_out, rtol, atol, typ,
                                            h_max, max_steps, y_outs + b * n_out * NS, stats + b * 6, y_lasts + b * NS);
}

/* rodas.py's observe_cols, one lane of a batch: only the records cols[0..n_cols-1] (as doubles). */
void hydro_observe_cols_lane(long lane, long lanes, long n_runs, const double *t_out, long n_out,
                             const double *y_outs, const double *ths, long n_th, const double *tab, long cols,
                             const double *idx, long n_idx, double *outs, long only_outputs) {
    double dy[NSX], rec[NR];
    for (long b = lane; b < n_runs; b += lanes) {
        const double *y_out = y_outs + b * n_out * NS, *th = ths + b * n_th;
        double *out = outs + b * n_out * n_idx;
        for (long k = 0; k < n_out; k++) {
            if (only_outputs)   /* idx all declared outputs': the generated outputs computes just those */
                k_outputs(t_out[k], y_out + k * NS, th, tab, cols, dy, rec);
            else
                k_rhs(t_out[k], y_out + k * NS, th, tab, cols, dy, rec);
            for (long j = 0; j < n_idx; j++) out[k * n_idx + j] = rec[(long)idx[j]];
        }
    }
}

void hydro_rhs(double t, const double *y, const double *th, const double *tab, long cols, double *dy, double *rec) {
    k_rhs(t, y, th, tab, cols, dy, rec);
}

void hydro_deriv(double t, const double *y, const double *th, const double *tab, long cols, double *dy) {
    k_deriv(t, y, th, tab, cols, dy);
}
