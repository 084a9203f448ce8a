"""RODAS4 (Hairer & Wanner, Solving ODEs II, §IV.7): L-stable, stiffly accurate Rosenbrock 4(3).

This file is a template, not an importable module: the compiler appends its text to the generated
module, after `rhs`, `deriv`, `jit`, `prange`, `np`, `N_REC` and `N_STATES` are defined there, so
that the integrator and the right-hand side are compiled together (numba) or run together as plain
Python (debugging).
Why not a library: no maintained stiff integrator calls a numba right-hand side without a Python
round trip per call, except numbalsoda, which has no wheels and needs a Fortran compiler.
Why hand-written linear algebra: n is about 10, where a LAPACK call costs more than the work. The
step factorises its matrix with the generated module's `lu_factor` (straight-line code on the
Jacobian's structure, sparsity.lu_kernels) and falls back to the dense inverse below, with partial
pivoting, when that meets a small pivot (or the circuit is too large for straight-line code).
The Jacobian is a column-coloured forward difference (see sparsity.py), reused after a rejected step.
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
RO_M = np.array([1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950, 1.0, 1.0])


@jit
def invert(m, inv):
    """inv = m^-1 by Gauss-Jordan with partial pivoting (m is overwritten); False if singular.

    An explicit inverse turns each of a step's six solves into one matrix-vector product, and
    rows with a zero multiplier (the Jacobian is sparse) are skipped.
    """
    n = N_STATES
    for i in range(n):
        for j in range(n):
            inv[i, j] = 0.0
        inv[i, i] = 1.0
    for k in range(n):
        p = k
        big = abs(m[k, k])
        for i in range(k + 1, n):
            if abs(m[i, k]) > big:
                big = abs(m[i, k])
                p = i
        if big == 0.0 or not math.isfinite(big):
            return False
        if p != k:
            for j in range(n):
                m[k, j], m[p, j] = m[p, j], m[k, j]
                inv[k, j], inv[p, j] = inv[p, j], inv[k, j]
        d = 1.0 / m[k, k]
        for j in range(n):
            m[k, j] *= d
            inv[k, j] *= d
        for i in range(n):
            f = m[i, k]
            if i != k and f != 0.0:
                for j in range(n):
                    m[i, j] -= f * m[k, j]
                    inv[i, j] -= f * inv[k, j]
    return True


@jit
def error_norm(e, y, y1, rtol, atol):
    acc = 0.0
    n = N_STATES
    for i in range(n):
        sc = atol[i] + rtol * max(abs(y[i]), abs(y1[i]))
        acc += (e[i] / sc) * (e[i] / sc)
    r = math.sqrt(acc / n)
    return r if math.isfinite(r) else 1e300


@jit
def jacobian_structure(th, pattern, color):
    """The pattern for this theta's effect switches, and a greedy colouring of its columns
    (densest first): columns of one colour share no row, so they are perturbed together."""
    n = pattern.shape[0]
    pattern[:, :] = JAC_BASE
    for g in range(JAC_GATE_INDEX.shape[0]):
        if (th[JAC_GATE_INDEX[g]] > 0.5) == JAC_GATE_ON[g]:
            pattern |= JAC_GATE_EXTRA[g]
    order = np.argsort(-pattern.sum(axis=0), kind="mergesort")
    used = np.zeros((n + 1, n), dtype=np.bool_)
    n_color = 0
    for j in order:
        c = 0
        while c < n_color:
            clash = False
            for i in range(n):
                if pattern[i, j] and used[c, i]:
                    clash = True
                    break
            if not clash:
                break
            c += 1
        if c == n_color:
            n_color += 1
        color[j] = c
        for i in range(n):
            if pattern[i, j]:
                used[c, i] = True
    return n_color


@jit
def jacobian(t, y, f0, th, tab, typ, jac, ft, tmp, dys, pattern, color, n_color):
    """Forward-difference Jacobian and ∂f/∂t at (t, y); returns the calls made.

    Columns of one colour (column n is t) touch disjoint rows of the pattern, so they are
    perturbed together: one rhs call per colour instead of one per column.
    """
    n = N_STATES
    for j in range(n):  # dys[0] keeps y, dys[1] the increments (indexed: no slices)
        dys[0, j] = y[j]
        dys[1, j] = 1.5e-8 * max(abs(y[j]), typ[j])
    dys[1, n] = 1.5e-8 * max(abs(t), 1.0)
    for c in range(n_color):
        tc = t
        for j in range(n + 1):
            if color[j] == c:
                if j < n:
                    y[j] = dys[0, j] + dys[1, j]
                else:
                    tc = t + dys[1, n]
        deriv(tc, y, th, tab, tmp)
        for j in range(n + 1):
            if color[j] != c:
                continue
            if j < n:
                y[j] = dys[0, j]
            for i in range(n):
                v = (tmp[i] - f0[i]) / dys[1, j] if pattern[i, j] else 0.0
                if j < n:
                    jac[i * n + j] = v
                else:
                    ft[i] = v
    return n_color


@jit
def rodas_step(t, h, y, f0, jac, ft, th, tab, mat, jinv, lu, dinv, ks, ys, fs, y1):
    """One RODAS4 step from (t, y) of size h into y1; returns False if the matrix is singular."""
    n = N_STATES
    g = 1.0 / (h * RO_GAMMA)
    factored = lu_factor(jac, g, lu, dinv) > 0.5
    if not factored:
        for i in range(n):
            for j in range(n):
                mat[i, j] = -jac[i * n + j]
            mat[i, i] += g
        if not invert(mat, jinv):
            return False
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
                a = RO_A[s, j]
                for i in range(n):
                    ys[i] += a * ks[j, i]
            deriv(t + RO_ALPHA[s] * h, ys, th, tab, fs)
        hg = h * RO_GAMMA_I[s]
        for i in range(n):
            ys[i] = fs[i] + hg * ft[i]
        for j in range(s):
            c = RO_C[s, j] * h_inv
            for i in range(n):
                ys[i] += c * ks[j, i]
        if factored:
            lu_solve(lu, dinv, ys, ks[s])
            continue
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += jinv[i, j] * ys[j]
            ks[s, i] = acc
    for i in range(n):
        y1[i] = y[i]
    for j in range(6):
        for i in range(n):
            y1[i] += RO_M[j] * ks[j, i]
    return True


@jit
def hermite(t0, y0, f0, t1, y1, f1, t, out, k):
    """out[k] = the cubic Hermite interpolant at t in [t0, t1]."""
    h = t1 - t0
    s = (t - t0) / h
    h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s)
    h10 = s * (1.0 - s) * (1.0 - s)
    h01 = s * s * (3.0 - 2.0 * s)
    h11 = s * s * (s - 1.0)
    for i in range(N_STATES):
        out[k, i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i]


@jit
def integrate(y0, th, tab, t_out, rtol, atol, typ, h_max, max_steps, y_out, stats, y_last):
    """Integrate from t_out[0] to t_out[-1]; y_out[k] = y(t_out[k]) by cubic Hermite.

    Returns 0 on success, 1 if the step size fell below its floor, 2 if the matrix was singular,
    3 if max_steps was reached. stats = [rhs calls, Jacobians, accepted, rejected, t reached,
    step size]: a non-zero stats[5] on entry is the first step to try (continuing a run).
    """
    n = y0.shape[0]
    if n == 0:  # a circuit of boundaries only (a prescribed-motion bench): nothing to integrate
        stats[4] = t_out[-1]
        return 0
    y = y0.copy()
    f0, f1, ft, tmp = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    ys, fs, y1 = np.empty(n), np.empty(n), np.empty(n)
    jac, mat = np.zeros(n * n), np.empty((n, n))   # jac flat, row-major, as lu_factor reads it
    jinv, lu, dinv = np.empty((n, n)), np.empty(GEN_LU_NNZ), np.empty(n)
    dys = np.empty((2, n + 1))
    pattern = np.empty((n, n + 1), dtype=np.bool_)
    color = np.empty(n + 1, dtype=np.int64)
    n_color = jacobian_structure(th, pattern, color)
    ks = np.empty((6, n))
    t = t_out[0]
    t_end = t_out[-1]
    deriv(t, y, th, tab, f0)
    nfev, njac, nacc, nrej, status = 1, 0, 0, 0, 0
    y_out[0, :] = y
    k_out = 1
    h = min(stats[5] if stats[5] > 0.0 else 1e-5, h_max)
    need_jac = True
    rejected = False
    h_acc, err_acc = 0.0, 1.0
    while t < t_end:
        if nacc + nrej >= max_steps:
            status = 3
            break
        h = min(h, h_max)
        if t + 1.01 * h > t_end:
            h = t_end - t
        if need_jac:
            nfev += jacobian(t, y, f0, th, tab, typ, jac, ft, tmp, dys, pattern, color, n_color)
            njac += 1
            need_jac = False
        if not rodas_step(t, h, y, f0, jac, ft, th, tab, mat, jinv, lu, dinv, ks, ys, fs, y1):
            status = 2
            break
        nfev += 5
        err = error_norm(ks[5], y, y1, rtol, atol)
        if err <= 1.0:
            t1 = t + h
            deriv(t1, y1, th, tab, f1)
            nfev += 1
            while k_out < t_out.shape[0] and t_out[k_out] <= t1:
                hermite(t, y, f0, t1, y1, f1, t_out[k_out], y_out, k_out)
                k_out += 1
            t = t1
            y[:] = y1
            f0[:] = f1
            nacc += 1
            need_jac = True
            # Gustafsson's predictive controller (as in Hairer's rodas.f): it looks at the last
            # two accepted errors, which keeps the step from overshooting into a rejection.
            fac = min(5.0, max(1.0 / 6.0, err ** 0.25 / 0.9))
            if h_acc > 0.0:
                gus = (h_acc / h) * (err * err / err_acc) ** 0.25 / 0.9
                fac = max(fac, min(5.0, max(1.0 / 6.0, gus)))
            h_acc, err_acc = h, max(1e-2, err)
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
    stats[0], stats[1], stats[2], stats[3], stats[4], stats[5] = nfev, njac, nacc, nrej, t, h
    y_last[:] = y
    return status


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
def observe_cols(t_out, y_out, th, tab, cols, out):
    """The records `cols` (their indices, as floats) at the output times: a batch that keeps one
    of a circuit's records writes one column, not all of them (the seal's 13, the crane's 60)."""
    y, dy, rec = np.empty(N_STATES), np.empty(N_STATES), np.empty(N_REC)
    for k in range(t_out.shape[0]):
        for i in range(N_STATES):
            y[i] = y_out[k, i]
        rhs(t_out[k], y, th, tab, dy, rec)
        for j in range(cols.shape[0]):
            out[k, j] = rec[int(cols[j])]


@jit_parallel
def observe_cols_batch(t_out, y_outs, ths, tab, cols, outs, lanes):
    n = ths.shape[0]
    for lane in prange(lanes):
        for b in range(lane, n, lanes):
            observe_cols(t_out, y_outs[b], ths[b], tab, cols, outs[b])
