/* RODAS4, the C twin of solve/rodas.py: the same algorithm statement for statement, so that a
   circuit compiled by a C compiler (csolver.py) gives the numba module's numbers to the last bit
   (tested on the bundled circuits). Edit both files together.

   csolver.py puts before this text: <math.h>, NS (states), NR (records), NG (effect gates), the
   Jacobian pattern as flat indices JAC_BASE_IDX, JAC_GATE_INDEX, JAC_GATE_ON, JAC_GATE_PTR, JAC_GATE_IDX, (for
   NS > csolver.SPARSE_MIN) the sparse L U structure, the tableau RO_* from
   rodas.py, and the circuit's kernels with k_rhs, k_deriv and the L U k_lu_factor, k_lu_solve
   (ctranslate.py). */
#include <stdlib.h>
#include <string.h>

#define NSX (NS > 0 ? NS : 1)

#if SPARSE
/* Large circuits (NS > csolver.SPARSE_MIN): the iteration matrix M = I/(h γ) - J factorised as
   L U on the structure csolver.py found from the Jacobian pattern (a minimum-degree order PERM,
   its fill, row i's columns LU_COL[LU_PTR[i]..LU_PTR[i+1]) sorted, the diagonal at LU_DIAG[i],
   M_SRC the dense index of J it comes from or -1 for fill), then solved by substitution: O(nnz)
   a step instead of the dense inverse's O(n³). The pivots are taken in that order, without a
   search: one that is small against its row (or not finite) returns 0, and the step falls back to
   the dense Gauss-Jordan with partial pivoting below, so a hard matrix costs time, not accuracy. */
static int sparse_lu(const double *jac, double g, double *lu, double *w) {
    for (int i = 0; i < NS; i++) {
        const long a = LU_PTR[i], b = LU_PTR[i + 1], d = LU_DIAG[i];
        double big = 0.0;
        for (long q = a; q < b; q++) {
            const long src = M_SRC[q];
            double v = src >= 0 ? -jac[src] : 0.0;
            if (q == d) v += g;
            w[LU_COL[q]] = v;
            if (fabs(v) > big) big = fabs(v);
        }
        for (long q = a; q < d; q++) {
            const int k = LU_COL[q];
            const double l = w[k] / lu[LU_DIAG[k]];
            w[k] = l;
            for (long r = LU_DIAG[k] + 1; r < LU_PTR[k + 1]; r++) w[LU_COL[r]] -= l * lu[r];
        }
        const double piv = w[i];
        if (!isfinite(piv) || !(fabs(piv) > PIVOT_MIN * big)) return 0;
        for (long q = a; q < b; q++) lu[q] = w[LU_COL[q]];
    }
    return 1;
}

static void sparse_solve(const double *lu, const double *b, double *x, double *z) {
    for (int i = 0; i < NS; i++) {
        double s = b[PERM[i]];
        for (long q = LU_PTR[i]; q < LU_DIAG[i]; q++) s -= lu[q] * z[LU_COL[q]];
        z[i] = s;
    }
    for (int i = NS - 1; i >= 0; i--) {
        double s = z[i];
        for (long q = LU_DIAG[i] + 1; q < LU_PTR[i + 1]; q++) s -= lu[q] * z[LU_COL[q]];
        z[i] = s / lu[LU_DIAG[i]];
    }
    for (int i = 0; i < NS; i++) x[PERM[i]] = z[i];
}
#endif

static int invert(double *m, double *inv) {
    /* inv = m^-1 by Gauss-Jordan with partial pivoting (m is overwritten); 0 if singular */
    const int n = NS;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) inv[i * n + j] = 0.0;
        inv[i * n + i] = 1.0;
    }
    for (int k = 0; k < n; k++) {
        int p = k;
        double big = fabs(m[k * n + k]);
        for (int i = k + 1; i < n; i++)
            if (fabs(m[i * n + k]) > big) { big = fabs(m[i * n + k]); p = i; }
        if (big == 0.0 || !isfinite(big)) return 0;
        if (p != k)
            for (int j = 0; j < n; j++) {
                double a = m[k * n + j]; m[k * n + j] = m[p * n + j]; m[p * n + j] = a;
                double b = inv[k * n + j]; inv[k * n + j] = inv[p * n + j]; inv[p * n + j] = b;
            }
        const double d = 1.0 / m[k * n + k];
        for (int j = 0; j < n; j++) { m[k * n + j] *= d; inv[k * n + j] *= d; }
        for (int i = 0; i < n; i++) {
            const double f = m[i * n + k];
            if (i != k && f != 0.0)
                for (int j = 0; j < n; j++) {
                    m[i * n + j] -= f * m[k * n + j];
                    inv[i * n + j] -= f * inv[k * n + j];
                }
        }
    }
    return 1;
}

static double error_norm(const double *e, const double *y, const double *y1, double rtol, const double *atol) {
    double acc = 0.0;
    for (int i = 0; i < NS; i++) {
        const double sc = atol[i] + rtol * fmax(fabs(y[i]), fabs(y1[i]));
        acc += (e[i] / sc) * (e[i] / sc);
    }
    const double r = sqrt(acc / NS);
    return isfinite(r) ? r : 1e300;
}

static int jacobian_structure(const double *th, unsigned char *pattern, long *color) {
    /* the pattern for this theta's effect switches; greedy colouring, densest column first */
    const int n = NS, w = NS + 1;
    memset(pattern, 0, sizeof(unsigned char) * n * w);
    for (long q = 0; q < JAC_BASE_NNZ; q++) pattern[JAC_BASE_IDX[q]] = 1;
    for (int g = 0; g < NG; g++)
        if ((th[JAC_GATE_INDEX[g]] > 0.5) == JAC_GATE_ON[g])
            for (long q = JAC_GATE_PTR[g]; q < JAC_GATE_PTR[g + 1]; q++) pattern[JAC_GATE_IDX[q]] = 1;
    int order[NS + 1], count[NS + 1];
    for (int j = 0; j < w; j++) {
        count[j] = 0;
        for (int i = 0; i < n; i++) count[j] += pattern[i * w + j];
    }
    for (int j = 0; j < w; j++) {   /* stable sort by falling count: np.argsort(-count, "mergesort") */
        int k = j;
        while (k > 0 && count[order[k - 1]] < count[j]) { order[k] = order[k - 1]; k--; }
        order[k] = j;
    }
    unsigned char *used = calloc((size_t)(n + 1) * n, 1);
    int n_color = 0;
    for (int o = 0; o < w; o++) {
        const int j = order[o];
        int c = 0;
        while (c < n_color) {
            int clash = 0;
            for (int i = 0; i < n; i++)
                if (pattern[i * w + j] && used[c * n + i]) { clash = 1; break; }
            if (!clash) break;
            c++;
        }
        if (c == n_color) n_color++;
        color[j] = c;
        for (int i = 0; i < n; i++)
            if (pattern[i * w + j]) used[c * n + i] = 1;
    }
    free(used);
    return n_color;
}

static int jacobian(double t, double *y, const double *f0, const double *th, const double *tab, long cols,
                    const double *typ, double *jac, double *ft, double *tmp, double *dys,
                    const long *col_ptr, const int *col_row, const long *color, int n_color) {
    /* forward differences, one rhs call per colour; column n is t. Only the pattern's rows of each
       column are written (col_ptr/col_row, the pattern by columns): the rest of jac and ft stays
       the zero it was set to, and a column costs its entries, not n. */
    const int n = NS, w = NS + 1;
    for (int j = 0; j < n; j++) {
        dys[j] = y[j];
        dys[w + j] = 1.5e-8 * fmax(fabs(y[j]), typ[j]);
    }
    dys[w + n] = 1.5e-8 * fmax(fabs(t), 1.0);
    for (int c = 0; c < n_color; c++) {
        double tc = t;
        for (int j = 0; j < w; j++)
            if (color[j] == c) {
                if (j < n) y[j] = dys[j] + dys[w + j];
                else tc = t + dys[w + n];
            }
        k_deriv(tc, y, th, tab, cols, tmp);
        for (int j = 0; j < w; j++) {
            if (color[j] != c) continue;
            if (j < n) y[j] = dys[j];
            for (long q = col_ptr[j]; q < col_ptr[j + 1]; q++) {
                const int i = col_row[q];
                const double v = (tmp[i] - f0[i]) / dys[w + j];
                if (j < n) jac[i * n + j] = v;
                else ft[i] = v;
            }
        }
    }
    return n_color;
}

static int rodas_step(double t, double h, const double *y, const double *f0, const double *jac, const double *ft,
                      const double *th, const double *tab, long cols, double *mat, double *jinv, double *glu,
                      double *dinv, double *ks, double *ys, double *fs, double *y1, double *lu, double *w) {
    const int n = NS;
    const double g = 1.0 / (h * RO_GAMMA);
    const int factored = k_lu_factor(jac, g, glu, dinv) > 0.5;   /* the generated straight-line L U */
    int sparse = 0;
#if SPARSE
    if (!factored) sparse = sparse_lu(jac, g, lu, w);
#else
    (void)lu; (void)w;
#endif
    if (!factored && !sparse) {
        for (int i = 0; i < n; i++) {
            for (int j = 0; j < n; j++) mat[i * n + j] = -jac[i * n + j];
            mat[i * n + i] += g;
        }
        if (!invert(mat, jinv)) return 0;
    }
    const double h_inv = 1.0 / h;
    for (int s = 0; s < 6; s++) {
        if (s == 0) {
            for (int i = 0; i < n; i++) fs[i] = f0[i];
        } else {
            for (int i = 0; i < n; i++) ys[i] = y[i];
            for (int j = 0; j < s; j++) {
                const double a = RO_A[s][j];
                for (int i = 0; i < n; i++) ys[i] += a * ks[j * n + i];
            }
            k_deriv(t + RO_ALPHA[s] * h, ys, th, tab, cols, fs);
        }
        const double hg = h * RO_GAMMA_I[s];
        for (int i = 0; i < n; i++) ys[i] = fs[i] + hg * ft[i];
        for (int j = 0; j < s; j++) {
            const double c = RO_C[s][j] * h_inv;
            for (int i = 0; i < n; i++) ys[i] += c * ks[j * n + i];
        }
        if (factored) {
            k_lu_solve(glu, dinv, ys, ks + s * n);
            continue;
        }
#if SPARSE
        if (sparse) {
            sparse_solve(lu, ys, ks + s * n, w);
            continue;
        }
#endif
        for (int i = 0; i < n; i++) {
            double acc = 0.0;
            for (int j = 0; j < n; j++) acc += jinv[i * n + j] * ys[j];
            ks[s * n + i] = acc;
        }
    }
    for (int i = 0; i < n; i++) y1[i] = y[i];
    for (int j = 0; j < 6; j++)
        for (int i = 0; i < n; i++) y1[i] += RO_M[j] * ks[j * n + i];
    return 1;
}

static void hermite(double t0, const double *y0, const double *f0, double t1, const double *y1, const double *f1,
                    double t, double *out) {
    const double h = t1 - t0, s = (t - t0) / h;
    const double h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s), h10 = s * (1.0 - s) * (1.0 - s);
    const double h01 = s * s * (3.0 - 2.0 * s), h11 = s * s * (s - 1.0);
    for (int i = 0; i < NS; i++) out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
}

static double clip_step(double a, double b) { return b < a ? b : a; }   /* Python's min(a, b) */

/* Integrate from t_out[0] to t_out[n_out - 1]; as rodas.py's integrate (status 0-3, stats). */
long hydro_integrate(const double *y0, const double *th, const double *tab, long cols, const double *t_out,
                     long n_out, double rtol, const double *atol, const double *typ, double h_max, long max_steps,
                     double *y_out, double *stats, double *y_last) {
    const int n = NS;
    if (n == 0) { stats[4] = t_out[n_out - 1]; return 0; }
    double *work = malloc(sizeof(double) * (size_t)(16 * n + 3 * n * n + 2 * (n + 1) + LU_NNZ + (long)GEN_LU_NNZ));
    double *y = work, *f0 = y + n, *f1 = f0 + n, *ft = f1 + n, *tmp = ft + n, *ys = tmp + n, *fs = ys + n;
    double *y1 = fs + n, *ks = y1 + n, *jac = ks + 6 * n, *mat = jac + n * n, *jinv = mat + n * n;
    double *dys = jinv + n * n, *w = dys + 2 * (n + 1), *lu = w + n, *dinv = lu + LU_NNZ, *glu = dinv + n;
    unsigned char *pattern = malloc((size_t)NSX * (NS + 1));   /* on the heap: n² bytes at 1000 states */
    long color[NS + 1];
    const int n_color = jacobian_structure(th, pattern, color);
    long *col_ptr = malloc(sizeof(long) * (size_t)(n + 2));
    long nnz = 0;
    for (int j = 0; j <= n; j++)
        for (int i = 0; i < n; i++) nnz += pattern[i * (n + 1) + j];
    int *col_row = malloc(sizeof(int) * (size_t)(nnz > 0 ? nnz : 1));
    nnz = 0;
    for (int j = 0; j <= n; j++) {
        col_ptr[j] = nnz;
        for (int i = 0; i < n; i++)
            if (pattern[i * (n + 1) + j]) col_row[nnz++] = i;
    }
    col_ptr[n + 1] = nnz;
    memset(jac, 0, sizeof(double) * (size_t)n * n);   /* entries outside the pattern: zero, always */
    memset(ft, 0, sizeof(double) * (size_t)n);
    for (int i = 0; i < n; i++) y[i] = y0[i];
    double t = t_out[0];
    const double t_end = t_out[n_out - 1];
    k_deriv(t, y, th, tab, cols, f0);
    long nfev = 1, njac = 0, nacc = 0, nrej = 0, status = 0;
    for (int i = 0; i < n; i++) y_out[i] = y[i];
    long k_out = 1;
    double h = clip_step(stats[5] > 0.0 ? stats[5] : 1e-5, h_max);
    int need_jac = 1, rejected = 0;
    double h_acc = 0.0, err_acc = 1.0;
    while (t < t_end) {
        if (nacc + nrej >= max_steps) { status = 3; break; }
        h = clip_step(h, h_max);
        if (t + 1.01 * h > t_end) h = t_end - t;
        if (need_jac) {
            nfev += jacobian(t, y, f0, th, tab, cols, typ, jac, ft, tmp, dys, col_ptr, col_row, color, n_color);
            njac += 1;
            need_jac = 0;
        }
        if (!rodas_step(t, h, y, f0, jac, ft, th, tab, cols, mat, jinv, glu, dinv, ks, ys, fs, y1, lu, w)) {
            status = 2;
            break;
        }
        nfev += 5;
        const double err = error_norm(ks + 5 * n, y, y1, rtol, atol);
        if (err <= 1.0) {
            const double t1 = t + h;
            k_deriv(t1, y1, th, tab, cols, f1);
            nfev += 1;
            while (k_out < n_out && t_out[k_out] <= t1) {
                hermite(t, y, f0, t1, y1, f1, t_out[k_out], y_out + k_out * n);
                k_out += 1;
            }
            t = t1;
            for (int i = 0; i < n; i++) { y[i] = y1[i]; f0[i] = f1[i]; }
            nacc += 1;
            need_jac = 1;
            double fac = fmin(5.0, fmax(1.0 / 6.0, pow(err, 0.25) / 0.9));   /* Gustafsson, as rodas.py */
            if (h_acc > 0.0) {
                const double gus = (h_acc / h) * pow(err * err / err_acc, 0.25) / 0.9;
                fac = fmax(fac, fmin(5.0, fmax(1.0 / 6.0, gus)));
            }
            h_acc = h;
            err_acc = fmax(1e-2, err);
            const double h_new = h / fac;
            h = rejected ? clip_step(h_new, h) : h_new;
            rejected = 0;
        } else {
            nrej += 1;
            h /= fmin(5.0, fmax(1.0 / 6.0, pow(err, 0.25) / 0.9));
            rejected = 1;
        }
        if (h < 1e-13 * fmax(1.0, fabs(t))) { status = 1; break; }
    }
    stats[0] = nfev; stats[1] = njac; stats[2] = nacc; stats[3] = nrej; stats[4] = t; stats[5] = h;
    for (int i = 0; i < n; i++) y_last[i] = y[i];
    free(work);
    free(pattern);
    free(col_ptr);
    free(col_row);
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
                             const double *idx, long n_idx, double *outs) {
    double dy[NSX], rec[NR];
    for (long b = lane; b < n_runs; b += lanes) {
        const double *y_out = y_outs + b * n_out * NS, *th = ths + b * n_th;
        double *out = outs + b * n_out * n_idx;
        for (long k = 0; k < n_out; k++) {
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
