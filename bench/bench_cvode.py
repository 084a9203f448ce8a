"""A same-run peer from the family Modelica tools and Simscape use: SUNDIALS CVODE (BDF, variable
order) on the same generated C right-hand side as hydro's RODAS4, dense and with KLU (issue 26).

Needs Debian's libsundials-dev (SUNDIALS 6, with KLU):  apt install libsundials-dev
Run:  python bench/bench_cvode.py

The circuit's C text (hydrolib.compile.csolver.c_source: its kernels, k_deriv and RODAS4, translated) is
compiled once more with a small CVODE driver appended; the driver's Jacobian for KLU is the same
coloured forward difference RODAS4 uses (rodas.py's jacobian, translated, on the same pattern), stored CSC.
Each solver is timed in the same process, medians of 5; the error is the largest |Δp2| against
RODAS4 at rtol 1e-9, as bench_crane.py measures it, and CVODE's rtol is swept to find the one
that reaches hydro's own accuracy.
"""
from __future__ import annotations

import ctypes
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from hydrolib.compile import csolver  # noqa: E402
from hydrolib.loading import load_model  # noqa: E402
from hydrolib.solve.simulate import SolverOptions, initial_state, input_table, simulate  # noqa: E402

DRIVER = r"""
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunlinsol/sunlinsol_klu.h>

typedef struct {
    const double *th, *tab, *typ; long cols; long nfev;
    unsigned char *pattern, *used; long *color, *order, *count; long n_color; long *col_ptr, *col_row;
    double *jac, *ft, *tmp, *dys, *f0;
} UD;

static int rhs_fn(realtype t, N_Vector y, N_Vector ydot, void *data) {
    UD *u = (UD *)data;
    k_deriv(t, N_VGetArrayPointer(y), u->th, u->tab, u->cols, N_VGetArrayPointer(ydot));
    u->nfev++;
    return 0;
}

/* KLU's Jacobian: RODAS4's coloured forward difference on the same pattern, stored CSC */
static int jac_fn(realtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *data, N_Vector t1, N_Vector t2, N_Vector t3) {
    UD *u = (UD *)data;
    const int n = NS;
    double *yy = N_VGetArrayPointer(y), *f = N_VGetArrayPointer(fy);
    u->nfev += k_jacobian(t, yy, f, u->th, u->tab, u->cols, u->typ, u->jac, u->ft, u->tmp, u->dys,
                          u->col_ptr, u->col_row, u->color, u->n_color);
    sunindextype *cp = SUNSparseMatrix_IndexPointers(J), *ri = SUNSparseMatrix_IndexValues(J);
    realtype *v = SUNSparseMatrix_Data(J);
    long q = 0;
    for (int j = 0; j < n; j++) {
        cp[j] = q;
        for (long k = u->col_ptr[j]; k < u->col_ptr[j + 1]; k++) { ri[q] = u->col_row[k]; v[q] = u->jac[u->col_row[k] * n + j]; q++; }
    }
    cp[n] = q;
    return 0;
}

long cvode_run(const double *y0, const double *th, const double *tab, long cols, const double *t_out, long n_out,
               double rtol, const double *atol, const double *typ, double h_max, int use_klu, double *y_out,
               double *stats) {
    const int n = NS;
    SUNContext ctx;
    SUNContext_Create(NULL, &ctx);
    N_Vector y = N_VNew_Serial(n, ctx), av = N_VNew_Serial(n, ctx);
    for (int i = 0; i < n; i++) { NV_Ith_S(y, i) = y0[i]; NV_Ith_S(av, i) = atol[i]; }
    UD u = {th, tab, typ, cols, 0};
    u.pattern = malloc((size_t)n * (n + 1)); u.used = malloc((size_t)n * (n + 1));
    u.color = malloc(sizeof(long) * (n + 1)); u.order = malloc(sizeof(long) * (n + 1));
    u.count = malloc(sizeof(long) * (n + 1));
    u.n_color = k_jacobian_structure(th, u.pattern, u.color, u.order, u.count, u.used);
    u.col_ptr = malloc(sizeof(long) * (n + 2));
    u.col_row = malloc(sizeof(long) * (size_t)n * (n + 1));
    k_pattern_columns(u.pattern, u.col_ptr, u.col_row);
    u.jac = calloc((size_t)n * n, sizeof(double)); u.ft = calloc(n, sizeof(double)); u.tmp = malloc(sizeof(double) * n);
    u.dys = malloc(sizeof(double) * 2 * (n + 1)); u.f0 = malloc(sizeof(double) * n);
    void *mem = CVodeCreate(CV_BDF, ctx);
    CVodeInit(mem, rhs_fn, t_out[0], y);
    CVodeSVtolerances(mem, rtol, av);
    CVodeSetUserData(mem, &u);
    CVodeSetMaxNumSteps(mem, 100000000);
    CVodeSetMaxStep(mem, h_max);
    SUNMatrix A; SUNLinearSolver LS;
    if (use_klu) {
        A = SUNSparseMatrix(n, n, u.col_ptr[n] > 0 ? u.col_ptr[n] : 1, CSC_MAT, ctx);
        LS = SUNLinSol_KLU(y, A, ctx);
    } else {
        A = SUNDenseMatrix(n, n, ctx);
        LS = SUNLinSol_Dense(y, A, ctx);
    }
    CVodeSetLinearSolver(mem, LS, A);
    if (use_klu) CVodeSetJacFn(mem, jac_fn);
    for (int i = 0; i < n; i++) y_out[i] = y0[i];
    long status = 0;
    for (long k = 1; k < n_out; k++) {
        realtype t;
        int flag = CVode(mem, t_out[k], y, &t, CV_NORMAL);
        if (flag < 0) { status = flag; break; }
        for (int i = 0; i < n; i++) y_out[k * n + i] = NV_Ith_S(y, i);
    }
    long nst, nfe, nje, nfeLS = 0;
    CVodeGetNumSteps(mem, &nst); CVodeGetNumRhsEvals(mem, &nfe); CVodeGetNumJacEvals(mem, &nje);
    CVodeGetNumLinRhsEvals(mem, &nfeLS);
    stats[0] = (double)(u.nfev + nfeLS); stats[1] = (double)nst; stats[2] = (double)nje;
    CVodeFree(&mem); SUNLinSolFree(LS); SUNMatDestroy(A); N_VDestroy(y); N_VDestroy(av); SUNContext_Free(&ctx);
    free(u.pattern); free(u.used); free(u.color); free(u.order); free(u.count); free(u.col_ptr); free(u.col_row); free(u.jac); free(u.ft); free(u.tmp);
    free(u.dys); free(u.f0);
    return status;
}
"""

LIBS = ["-lsundials_cvode", "-lsundials_nvecserial", "-lsundials_sunlinsoldense", "-lsundials_sunmatrixdense",
        "-lsundials_sunlinsolklu", "-lsundials_sunmatrixsparse", "-lklu", "-lm"]


def build(model) -> ctypes.CDLL:
    text = csolver.c_source(model.source, model.n_states, len(model.layout.records)) + DRIVER
    folder = Path(tempfile.mkdtemp(prefix="hydro_cvode_"))
    (folder / "c.c").write_text(text)
    cc = csolver.compiler()
    subprocess.run([cc, *[f for f in csolver.FLAGS if f != "-std=c99"], "-std=gnu99", "-I/usr/include/suitesparse",
                    str(folder / "c.c"),
                    "-o", str(folder / "c.so"), *LIBS], check=True, capture_output=True, text=True)
    lib = ctypes.CDLL(str(folder / "c.so"))
    lib.cvode_run.restype = ctypes.c_long
    return lib


def cvode(lib, model, values, t_out, rtol, klu):
    th = model.theta(values)
    tab = np.ascontiguousarray(input_table(model, th, None), float)
    y0 = initial_state(model, th, tab, model.integrator(True))
    n = model.n_states
    y_out, stats = np.zeros((t_out.size, n)), np.zeros(3)
    atol, typ = np.array(model.layout.atol), np.array(model.layout.typical)
    d = ctypes.POINTER(ctypes.c_double)
    p = lambda a: np.ascontiguousarray(a, float).ctypes.data_as(d)   # noqa: E731
    keep = [th, tab, t_out, atol, typ]
    t0 = time.perf_counter()
    status = lib.cvode_run(p(y0), p(th), p(tab), ctypes.c_long(tab.shape[1]), p(t_out), ctypes.c_long(t_out.size),
                           ctypes.c_double(rtol), p(atol), p(typ), ctypes.c_double(SolverOptions().h_max),
                           ctypes.c_int(int(klu)), y_out.ctypes.data_as(d), stats.ctypes.data_as(d))
    wall = time.perf_counter() - t0
    del keep
    return wall, status, y_out, stats


def crane() -> None:
    model, values = load_model(ROOT / "circuits" / "crane.yaml")
    vals = {**values, "psi": 3.0}
    ref = simulate(model, values=vals, options=SolverOptions(rtol=1e-9, h_max=0.005))
    i_p2 = model.layout.state_index["piston_side.p"]
    runs = [simulate(model, values=vals) for _ in range(5)]
    w_ro = statistics.median(r.stats["wall_s"] for r in runs)
    err_ro = np.abs(runs[0]["p2"] - ref["p2"]).max() / 1e5
    lib = build(model)
    print(f"the crane's 25 s cycle at psi = 3 (10 states), same process, medians of 5:")
    print(f"  {'solver':32s} {'wall ms':>8s} {'rhs':>8s} {'steps':>7s} {'|Δp2| bar':>9s} {'RODAS4 ×':>9s}")
    print(f"  {'hydro RODAS4 (C), rtol 5e-6':32s} {w_ro * 1e3:8.1f} {runs[0].stats['rhs_evals']:8d} "
          f"{runs[0].stats['steps']:7d} {err_ro:9.3f} {1.0:9.2f}")
    for klu in (False, True):
        for rtol in (1e-5, 1e-6, 1e-7, 1e-8):
            out = [cvode(lib, model, vals, ref.t, rtol, klu) for _ in range(5)]
            wall = statistics.median(o[0] for o in out)
            _, status, y, st = out[0]
            err = np.abs(y[:, i_p2] - ref.y[:, i_p2]).max() / 1e5 if status == 0 else float("nan")
            name = f"CVODE BDF {'KLU' if klu else 'dense'}, rtol {rtol:g}"
            print(f"  {name:32s} {wall * 1e3:8.1f} {int(st[0]):8d} {int(st[1]):7d} {err:9.3f} {wall / w_ro:9.2f}",
                  flush=True)


def line(n: int = 1000) -> None:
    from bench_scale import line_yaml
    from hydrolib.read.circuit import loads_circuit
    from hydrolib.compile.compiler import compile_circuit
    model = compile_circuit(loads_circuit(line_yaml(n), f"line{n}.yaml"))
    simulate(model, 1e-3)
    t_out = np.linspace(0.0, 1.0, 1001)
    ro = [simulate(model, 1.0, t_out=t_out) for _ in range(3)]
    w_ro = statistics.median(r.stats["wall_s"] for r in ro)
    lib = build(model)
    wall, status, y, st = min((cvode(lib, model, {}, t_out, 1e-6, True) for _ in range(3)), key=lambda o: o[0])
    dev = np.abs(y[-1] - ro[0].y[-1]).max() / 1e5
    print(f"\nthe line of {n} segments, 1 s: hydro RODAS4 (sparse L U) {w_ro:.3f} s, {ro[0].stats['steps']} steps; "
          f"CVODE BDF KLU rtol 1e-6 {wall:.3f} s, {int(st[1])} steps (status {status}, end state within {dev:.2g} bar)")


if __name__ == "__main__":
    if shutil.which("cc") is None or not Path("/usr/include/cvode/cvode.h").exists():
        sys.exit("needs a C compiler and SUNDIALS: apt install gcc libsundials-dev")
    crane()
    line()
