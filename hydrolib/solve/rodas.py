"""RODAS4 (Hairer & Wanner, Solving ODEs II, §IV.7): L-stable, stiffly accurate Rosenbrock 4(3).

The one text of the integrator. It is a template, not an importable module: the compiler appends
it to the generated module, after `rhs`, `deriv`, `lu_factor`, `lu_solve`, the Jacobian's pattern
(JAC_*), the sparse L U's structure (PERM, LU_*, M_SRC), `jit`, `prange`, `np` and `N_STATES` are
defined there. Three backends run it:
- numba compiles the module (the fast path where there is no C compiler);
- plain Python runs it as written (the debugger's: a breakpoint in a step);
- ctranslate.py translates the part above `# --- Python only ---` into C, which csolver.py
  compiles with the circuit's rhs (the fast path, with no numba import or compile).
So that one text can be all three, that part is written in the translator's subset: flat arrays
(row-major, `a[i * n + j]`), `int`, `int[]` and `byte[]` annotations where C needs integers
(loop counters are integers), a slice `a[k:]` only to pass an array's tail on, and every
workspace array carved from three buffers whose sizes `work_size`, `iwork_size` and `bwork_size`
give. Below the marker, the Python glue
(allocation, batches, observation); solve/rodas.c is its C counterpart and holds no arithmetic.

Why not a library: no maintained stiff integrator calls a numba right-hand side without a Python
round trip per call, except numbalsoda, which has no wheels and needs a Fortran compiler.
Why hand-written linear algebra: n is about 10, where a LAPACK call costs more than the work. The
step factorises its matrix with the generated module's `lu_factor` (straight-line code on the
Jacobian's structure, sparsity.lu_kernels, up to STRAIGHT_LU_MAX states) or, above SPARSE_MIN
states, with `sparse_lu` on index arrays; either falls back to the dense inverse below, with
partial pivoting, when it meets a small pivot.
The Jacobian is generated with the rhs (forward mode, compile/forward.py: EXACT_JAC = 1), or, where
that is refused or HYDRO_JACOBIAN=differences asks, a column-coloured forward difference (see
sparsity.py); either is reused after a rejected step.
"""
# ruff: noqa: F821
# --- template begins ---
RO_ALPHA = np.array([0.0, 0.386, 0.210, 0.630, 1.0, 1.0])
RO_GAMMA_I = np.array([0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0])
RO_GAMMA = 0.25
RO_A = np.zeros((6, 6))
RO_C = np.zeros((6, 6))
RO_A[1, 0] = 1.544
RO_A[2, 0], RO_A[2, 1] = 0.9466785280815826, 0.2557011698983284
RO_A[3, 0], RO_A[3, 1], RO_A[3, 2] = 3.314825187068521, 2.896124015972201, 0.9986419139977817
RO_A[4, 0:4] = [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950]
RO_A[5, 0:5] = [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950, 1.0]
RO_C[1, 0] = -5.6688
RO_C[2, 0], RO_C[2, 1] = -2.430093356833875, -0.2063599157091915
RO_C[3, 0], RO_C[3, 1], RO_C[3, 2] = -0.1073529058151375, -9.594562251023355, -20.47028614809616
RO_C[4, 0:4] = [7.496443313967647, -10.24680431464352, -33.99990352819905, 11.70890893206160]
RO_C[5, 0:5] = [8.083246795921522, -7.981132988064893, -31.52159432874371, 16.31930543123136,
                -6.058818238834054]
RO_A, RO_C = RO_A.ravel(), RO_C.ravel()   # flat, as every array here: RO_A[s * 6 + j]
RO_M = np.array([1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950, 1.0, 1.0])


@jit
def invert(m, inv) -> "int":
    """inv = m^-1 by Gauss-Jordan with partial pivoting (m is overwritten); 0 if singular.

    An explicit inverse turns each of a step's six solves into one matrix-vector product, and
    rows with a zero multiplier (the Jacobian is sparse) are skipped.
    """
    n: int = N_STATES
    for i in range(n):
        for j in range(n):
            inv[i * n + j] = 0.0
        inv[i * n + i] = 1.0
    for k in range(n):
        p: int = k
        big = abs(m[k * n + k])
        for i in range(k + 1, n):
            if abs(m[i * n + k]) > big:
                big = abs(m[i * n + k])
                p = i
        if big == 0.0 or not math.isfinite(big):
            return 0
        if p != k:
            for j in range(n):
                m[k * n + j], m[p * n + j] = m[p * n + j], m[k * n + j]
                inv[k * n + j], inv[p * n + j] = inv[p * n + j], inv[k * n + j]
        d = 1.0 / m[k * n + k]
        for j in range(n):
            m[k * n + j] *= d
            inv[k * n + j] *= d
        for i in range(n):
            f = m[i * n + k]
            if i != k and f != 0.0:
                for j in range(n):
                    m[i * n + j] -= f * m[k * n + j]
                    inv[i * n + j] -= f * inv[k * n + j]
    return 1


@jit
def sparse_lu(jac, g, lu, w) -> "int":
    """M = I g - J as L U on the structure the compiler found (sparsity.lu_structure: a
    minimum-fill order PERM, row i's columns LU_COL[LU_PTR[i]..LU_PTR[i+1]) sorted, its diagonal
    at LU_DIAG[i], M_SRC the entry of J each comes from or -1 for fill): O(nnz) a step instead of
    the dense inverse's O(n³). The pivots are taken in that order, without a search: one that is
    small against its row (or not finite) returns 0, and the step takes the dense inverse."""
    n: int = N_STATES
    for i in range(n):
        a: int = LU_PTR[i]
        b: int = LU_PTR[i + 1]
        d: int = LU_DIAG[i]
        big = 0.0
        for q in range(a, b):
            src: int = M_SRC[q]
            v = -jac[src] if src >= 0 else 0.0
            if q == d:
                v += g
            w[LU_COL[q]] = v
            if abs(v) > big:
                big = abs(v)
        for q in range(a, d):
            k: int = LU_COL[q]
            el = w[k] / lu[LU_DIAG[k]]
            w[k] = el
            for r in range(LU_DIAG[k] + 1, LU_PTR[k + 1]):
                w[LU_COL[r]] -= el * lu[r]
        piv = w[i]
        if not math.isfinite(piv) or not (abs(piv) > PIVOT_MIN * big):
            return 0
        for q in range(a, b):
            lu[q] = w[LU_COL[q]]
    return 1


@jit
def sparse_solve(lu, b, x, z):
    """x = M⁻¹ b from sparse_lu's factors, by substitution (z: a work vector)."""
    n: int = N_STATES
    for i in range(n):
        s = b[PERM[i]]
        for q in range(LU_PTR[i], LU_DIAG[i]):
            s -= lu[q] * z[LU_COL[q]]
        z[i] = s
    for i in range(n - 1, -1, -1):
        s = z[i]
        for q in range(LU_DIAG[i] + 1, LU_PTR[i + 1]):
            s -= lu[q] * z[LU_COL[q]]
        z[i] = s / lu[LU_DIAG[i]]
    for i in range(n):
        x[PERM[i]] = z[i]


@jit
def error_norm(e, y, y1, rtol, atol, wy, wy1):
    """The step's weighted RMS error. wy, wy1 (error_weights at y and y1) scale a state's error
    by what it stores per unit of it: a pressure in oil that has given way (vapour, released air)
    stores β/β_eff times the volume per pascal, so its tolerance in pascals shrinks by that much,
    and the tolerance on what the net holds stays what it is in liquid oil."""
    acc = 0.0
    n: int = N_STATES
    for i in range(n):
        sc = atol[i] + rtol * max(abs(y[i]), abs(y1[i]))
        ew = e[i] * max(wy[i], wy1[i])
        acc += (ew / sc) * (ew / sc)
    r = math.sqrt(acc / n)
    return r if math.isfinite(r) else 1e300


@jit
def jacobian_structure(th, pattern: "byte[]", color: "int[]", order: "int[]", count: "int[]",
                       used: "byte[]") -> "int":
    """The pattern (n × (n + 1), column n is t) for this theta's effect switches, and a greedy
    colouring of its columns, densest first: columns of one colour share no row, so they are
    perturbed together. Returns the number of colours."""
    n: int = N_STATES
    w: int = N_STATES + 1
    for q in range(n * w):
        pattern[q] = 0
    for q in range(JAC_BASE_NNZ):
        pattern[JAC_BASE_IDX[q]] = 1
    for g in range(JAC_N_GATES):
        if (th[JAC_GATE_INDEX[g]] > 0.5) == JAC_GATE_ON[g]:
            for q in range(JAC_GATE_PTR[g], JAC_GATE_PTR[g + 1]):
                pattern[JAC_GATE_IDX[q]] = 1
    for j in range(w):
        count[j] = 0
        for i in range(n):
            count[j] += pattern[i * w + j]
    for j in range(w):   # a stable sort by falling count (insertion: equal counts keep their order)
        k: int = j
        while k > 0 and count[order[k - 1]] < count[j]:
            order[k] = order[k - 1]
            k -= 1
        order[k] = j
    for q in range(w * n):
        used[q] = 0
    n_color: int = 0
    for o in range(w):
        j: int = order[o]
        c: int = 0
        while c < n_color:
            clash = False
            for i in range(n):
                if pattern[i * w + j] and used[c * n + i]:
                    clash = True
                    break
            if not clash:
                break
            c += 1
        if c == n_color:
            n_color += 1
        color[j] = c
        for i in range(n):
            if pattern[i * w + j]:
                used[c * n + i] = 1
    return n_color


@jit
def pattern_columns(pattern: "byte[]", col_ptr: "int[]", col_row: "int[]"):
    """The pattern by columns: column j's rows are col_row[col_ptr[j]..col_ptr[j+1])."""
    n: int = N_STATES
    nnz: int = 0
    for j in range(n + 1):
        col_ptr[j] = nnz
        for i in range(n):
            if pattern[i * (n + 1) + j]:
                col_row[nnz] = i
                nnz += 1
    col_ptr[n + 1] = nnz


@jit
def jacobian(t, y, f0, th, tab, typ, jac, ft, tmp, dys, col_ptr: "int[]", col_row: "int[]", color: "int[]",
             n_color: "int") -> "int":
    """Forward-difference Jacobian and ∂f/∂t at (t, y); returns the calls made.

    Columns of one colour (column n is t) touch disjoint rows of the pattern, so they are
    perturbed together: one rhs call per colour instead of one per column. Only the pattern's rows
    of each column are written: the rest of jac and ft stays the zero it was set to, and a column
    costs its entries, not n.
    """
    n: int = N_STATES
    w: int = N_STATES + 1
    for j in range(n):  # dys[:w] keeps y, dys[w:] the increments
        dys[j] = y[j]
        dys[w + j] = 1.5e-8 * max(abs(y[j]), typ[j])
    dys[w + n] = 1.5e-8 * max(abs(t), 1.0)
    for c in range(n_color):
        tc = t
        for j in range(w):
            if color[j] == c:
                if j < n:
                    y[j] = dys[j] + dys[w + j]
                else:
                    tc = t + dys[w + n]
        deriv(tc, y, th, tab, tmp)
        for j in range(w):
            if color[j] != c:
                continue
            if j < n:
                y[j] = dys[j]
            for q in range(col_ptr[j], col_ptr[j + 1]):
                i: int = col_row[q]
                v = (tmp[i] - f0[i]) / dys[w + j]
                if j < n:
                    jac[i * n + j] = v
                else:
                    ft[i] = v
    return n_color


@jit
def rodas_step(t, h, y, f0, jac, ft, th, tab, mat, jinv, glu, dinv, ks, ys, fs, y1, lu, w):
    """One RODAS4 step from (t, y) of size h into y1; returns 0 if the matrix is singular."""
    n: int = N_STATES
    g = 1.0 / (h * RO_GAMMA)
    factored = lu_factor(jac, g, glu, dinv) > 0.5   # the generated straight-line L U
    sparse = False
    if SPARSE and not factored:
        sparse = sparse_lu(jac, g, lu, w) > 0
    if not factored and not sparse:
        for i in range(n):
            for j in range(n):
                mat[i * n + j] = -jac[i * n + j]
            mat[i * n + i] += g
        if not invert(mat, jinv):
            return 0.0
    h_inv = 1.0 / h  # multiplied, not divided: 150 divisions a step
    for s in range(6):
        # sums over earlier stages as axpy's along the state vector, which the compiler vectorises
        if s == 0:
            for i in range(n):
                fs[i] = f0[i]
        else:
            for i in range(n):
                ys[i] = y[i]
            for j in range(s):
                a = RO_A[s * 6 + j]
                for i in range(n):
                    ys[i] += a * ks[j * n + i]
            deriv(t + RO_ALPHA[s] * h, ys, th, tab, fs)
        hg = h * RO_GAMMA_I[s]
        for i in range(n):
            ys[i] = fs[i] + hg * ft[i]
        for j in range(s):
            c = RO_C[s * 6 + j] * h_inv
            for i in range(n):
                ys[i] += c * ks[j * n + i]
        if factored:
            lu_solve(glu, dinv, ys, ks[s * n:])
        elif sparse:
            sparse_solve(lu, ys, ks[s * n:], w)
        else:
            for i in range(n):
                acc = 0.0
                for j in range(n):
                    acc += jinv[i * n + j] * ys[j]
                ks[s * n + i] = acc
    for i in range(n):
        y1[i] = y[i]
    for j in range(6):
        for i in range(n):
            y1[i] += RO_M[j] * ks[j * n + i]
    return 1.0


@jit
def hermite(t0, y0, f0, t1, y1, f1, t, out):
    """out = the cubic Hermite interpolant at t in [t0, t1]."""
    h = t1 - t0
    s = (t - t0) / h
    h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s)
    h10 = s * (1.0 - s) * (1.0 - s)
    h01 = s * s * (3.0 - 2.0 * s)
    h11 = s * s * (s - 1.0)
    for i in range(N_STATES):
        out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i]


@jit
def work_size() -> "int":
    """The doubles integrate_core carves its vectors and matrices from."""
    n: int = N_STATES
    return 18 * n + 3 * n * n + 2 * (n + 1) + LU_NNZ + GEN_LU_NNZ


@jit
def iwork_size() -> "int":
    """The integers it carves the colouring and the pattern's columns from."""
    n: int = N_STATES
    return n * (n + 1) + 4 * (n + 1) + 1


@jit
def bwork_size() -> "int":
    """The bytes it carves the pattern and the colouring's row marks from (bytes, not integers:
    they are cleared once a run, n² of them, 2 MB at 1000 states)."""
    n: int = N_STATES
    return 2 * n * (n + 1)


@jit
def integrate_core(y0, th, tab, t_out, n_out: "int", rtol, atol, typ, h_max, max_steps: "int", y_out, stats,
                   y_last, work, iwork: "int[]", bwork: "byte[]") -> "int":
    """Integrate from t_out[0] to t_out[n_out - 1]; y_out[k * n:(k + 1) * n] = y(t_out[k]) by
    cubic Hermite (work, iwork, bwork: work_size(), iwork_size() and bwork_size() long).

    Returns 0 on success, 1 if the step size fell below its floor, 2 if the matrix was singular,
    3 if max_steps was reached. stats = [rhs calls, Jacobians, accepted, rejected, t reached,
    step size]: a non-zero stats[5] on entry is the first step to try (continuing a run).
    """
    n: int = N_STATES
    if n == 0:  # a circuit of boundaries only (a prescribed-motion bench): nothing to integrate
        stats[4] = t_out[n_out - 1]
        return 0
    y = work[0:]
    f0 = work[n:]
    f1 = work[2 * n:]
    ft = work[3 * n:]
    tmp = work[4 * n:]
    ys = work[5 * n:]
    fs = work[6 * n:]
    y1 = work[7 * n:]
    w = work[8 * n:]
    dinv = work[9 * n:]
    ks = work[10 * n:]              # 6 n: the stages
    jac = work[16 * n:]             # n²: flat, row-major, as lu_factor reads it
    mat = work[16 * n + n * n:]
    jinv = work[16 * n + 2 * n * n:]
    dys = work[16 * n + 3 * n * n:]                 # 2 (n + 1)
    lu = work[16 * n + 3 * n * n + 2 * (n + 1):]    # LU_NNZ
    glu = work[16 * n + 3 * n * n + 2 * (n + 1) + LU_NNZ:]
    wy = work[16 * n + 3 * n * n + 2 * (n + 1) + LU_NNZ + GEN_LU_NNZ:]             # n: error weights at y
    wy1 = work[17 * n + 3 * n * n + 2 * (n + 1) + LU_NNZ + GEN_LU_NNZ:]            # n: and at y1
    col_row = iwork[0:]
    color = iwork[n * (n + 1):]
    order = iwork[n * (n + 1) + (n + 1):]
    count = iwork[n * (n + 1) + 2 * (n + 1):]
    col_ptr = iwork[n * (n + 1) + 3 * (n + 1):]   # n + 2
    pattern = bwork[0:]
    used = bwork[n * (n + 1):]
    n_color: int = jacobian_structure(th, pattern, color, order, count, used)
    pattern_columns(pattern, col_ptr, col_row)
    for q in range(n * n):   # entries outside the pattern: zero, always
        jac[q] = 0.0
    for i in range(n):
        ft[i] = 0.0
        y[i] = y0[i]
    t = t_out[0]
    t_end = t_out[n_out - 1]
    deriv(t, y, th, tab, f0)
    nfev: int = 1
    njac: int = 0
    nacc: int = 0
    nrej: int = 0
    status: int = 0
    for i in range(n):
        y_out[i] = y[i]
    k_out: int = 1
    h = min(stats[5] if stats[5] > 0.0 else 1e-5, h_max)
    need_jac = True
    rejected = False
    h_acc = 0.0
    err_acc = 1.0
    while t < t_end:
        if nacc + nrej >= max_steps:
            status = 3
            break
        h = min(h, h_max)
        if t + 1.01 * h > t_end:
            h = t_end - t
        if need_jac:
            if EXACT_JAC:   # generated with the rhs (compile/forward.py): no rhs calls
                jac_exact(t, y, th, tab, jac, ft)
            else:
                nfev += jacobian(t, y, f0, th, tab, typ, jac, ft, tmp, dys, col_ptr, col_row, color, n_color)
            njac += 1
            need_jac = False
        if not rodas_step(t, h, y, f0, jac, ft, th, tab, mat, jinv, glu, dinv, ks, ys, fs, y1, lu, w):
            status = 2
            break
        nfev += 5
        error_weights(y, th, wy)
        error_weights(y1, th, wy1)
        err = error_norm(ks[5 * n:], y, y1, rtol, atol, wy, wy1)
        if err <= 1.0:
            t1 = t + h
            deriv(t1, y1, th, tab, f1)
            nfev += 1
            while k_out < n_out and t_out[k_out] <= t1:
                hermite(t, y, f0, t1, y1, f1, t_out[k_out], y_out[k_out * n:])
                k_out += 1
            t = t1
            for i in range(n):
                y[i] = y1[i]
                f0[i] = f1[i]
            nacc += 1
            need_jac = True
            # Gustafsson's predictive controller (as in Hairer's rodas.f): it looks at the last
            # two accepted errors, which keeps the step from overshooting into a rejection.
            fac = min(5.0, max(1.0 / 6.0, err ** 0.25 / 0.9))
            if h_acc > 0.0:
                gus = (h_acc / h) * (err * err / err_acc) ** 0.25 / 0.9
                fac = max(fac, min(5.0, max(1.0 / 6.0, gus)))
            h_acc = h
            err_acc = max(1e-2, err)
            h_new = h / fac
            h = min(h_new, h) if rejected else h_new
            rejected = False
        else:
            nrej += 1
            h /= min(5.0, max(1.0 / 6.0, err ** 0.25 / 0.9))
            rejected = True
        if h < 1e-13 * max(1.0, abs(t)):
            status = 1
            break
    stats[0] = nfev
    stats[1] = njac
    stats[2] = nacc
    stats[3] = nrej
    stats[4] = t
    stats[5] = h
    for i in range(n):
        y_last[i] = y[i]
    return status


# --- Python only ---
@jit
def integrate(y0, th, tab, t_out, rtol, atol, typ, h_max, max_steps, y_out, stats, y_last):
    """integrate_core on buffers of its own; y_out is (times, states), as the callers keep it."""
    work = np.empty(work_size())
    iwork = np.empty(iwork_size(), dtype=np.int64)
    bwork = np.empty(bwork_size(), dtype=np.uint8)
    return integrate_core(y0, th, tab, t_out, t_out.shape[0], rtol, atol, typ, h_max, max_steps,
                          y_out.reshape(y_out.size), stats, y_last, work, iwork, bwork)


@jit_parallel
def integrate_batch(y0s, ths, tab, t_out, rtol, atol, typ, h_max, max_steps, y_outs, stats, y_lasts, status, lanes):
    """Every theta in parallel; lane k takes runs k, k + lanes, ... so that costly neighbours
    (a grid sorted by ψ) are spread over the cores instead of landing on one."""
    n = ths.shape[0]
    for lane in prange(lanes):
        for b in range(lane, n, lanes):
            status[b] = integrate(y0s[b], ths[b], tab, t_out, rtol, atol, typ, h_max, max_steps,
                                  y_outs[b], stats[b], y_lasts[b])


@jit
def observe(t_out, y_out, th, tab, rec_out):
    """Every recorded quantity at the output times (one rhs call each; rows copied by index,
    since a row slice per point would cost a third of the rhs call)."""
    y, dy, rec = np.empty(N_STATES), np.empty(N_STATES), np.empty(N_REC)
    for k in range(t_out.shape[0]):
        for i in range(N_STATES):
            y[i] = y_out[k, i]
        rhs(t_out[k], y, th, tab, dy, rec)
        for i in range(N_REC):
            rec_out[k, i] = rec[i]


@jit
def observe_cols(t_out, y_out, th, tab, cols, out, only_outputs=False):
    """The records `cols` (their indices, as floats) at the output times: a batch that keeps one
    of a circuit's records writes one column, not all of them (the seal's 13, the crane's 60).
    only_outputs: cols are all declared outputs', and the generated `outputs` computes just those."""
    y, dy, rec = np.empty(N_STATES), np.empty(N_STATES), np.empty(N_REC)
    for k in range(t_out.shape[0]):
        for i in range(N_STATES):
            y[i] = y_out[k, i]
        if only_outputs:
            outputs(t_out[k], y, th, tab, dy, rec)
        else:
            rhs(t_out[k], y, th, tab, dy, rec)
        for j in range(cols.shape[0]):
            out[k, j] = rec[int(cols[j])]


@jit_parallel
def observe_cols_batch(t_out, y_outs, ths, tab, cols, outs, lanes, only_outputs=False):
    n = ths.shape[0]
    for lane in prange(lanes):
        for b in range(lane, n, lanes):
            observe_cols(t_out, y_outs[b], ths[b], tab, cols, outs[b], only_outputs)
