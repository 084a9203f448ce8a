"""Linearisation: the Jacobian at a state, its modes (natural frequency, damping ratio, the states
that move), and the frequency response from a parameter input to a declared output.

The state is a simulation's at a time (t = 0 is the circuit at rest, held as its `initial:` says).
Derivatives are central differences of the compiled right-hand side, each state stepped by a
millionth of its size or its typical value. Regularised non-smooth laws (Coulomb friction through
tanh(v/v0), the orifice's laminar region) linearise to their slopes at the point: at rest, static
friction acts as a viscous damper F_s/v0, which is what a small oscillation about rest meets.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import HydroError
from ..solve.simulate import default_t_end, initial_state, input_table, simulate


# A mode below this fraction of the fastest one is a zero mode (an integrator, a position): the
# central differences leave such an eigenvalue at about 1e-8 of the others, on either side of 0,
# which is rounding, not a growing oscillation. Chosen: 1e-7, a thousand times that rounding.
ZERO_MODE = 1e-7


@dataclass
class Linearisation:
    t: float
    y: np.ndarray
    a: np.ndarray                 # ∂f/∂y
    states: list[str]
    theta: np.ndarray
    model: object

    def modes(self, top: int = 3) -> list[dict]:
        """Each eigenvalue (one of each complex pair): ω_n = |λ| [rad/s], ζ = -Re λ / |λ|, and the
        states with the largest share of its eigenvector (scaled by their typical size).

        A state nothing depends on (its column of A is zero: an integral that no gain reads) is a
        zero mode exactly, and is taken out before the eigenvalues are found: left in, it forms a
        Jordan block with the position it integrates, whose rounding puts eigenvalues of 1e-4
        rad/s on either side of zero that look like a slowly growing mode."""
        free = self._pure_integrators()
        keep = [i for i in range(len(self.states)) if i not in free]
        out = [self._mode(0j, [self.states[i]], True) for i in free]
        if not keep:
            return out
        lam, vec = np.linalg.eig(self.a[np.ix_(keep, keep)])
        typ = np.array(self.model.layout.typical)[keep]
        floor = ZERO_MODE * np.abs(lam).max(initial=0.0)
        for k in np.argsort(np.abs(lam)):
            if lam[k].imag < -1e-12:
                continue
            share = np.abs(vec[:, k]) / typ
            names = [self.states[keep[i]] for i in np.argsort(-share)[:top] if share[i] > 1e-3 * share.max()]
            out.append(self._mode(lam[k], names, abs(lam[k]) <= floor))
        return sorted(out, key=lambda m: m["natural_frequency"])

    def _pure_integrators(self) -> list[int]:
        """States whose column of A is zero, repeatedly (taking one out may free another)."""
        free, changed = [], True
        while changed:
            rest = [i for i in range(len(self.states)) if i not in free]
            new = [i for i in rest if not np.any(self.a[rest, i])]
            free += new
            changed = bool(new)
        return free

    @staticmethod
    def _mode(lam: complex, names: list[str], zero: bool) -> dict:
        w = abs(lam)
        return {"natural_frequency": float(w), "damping_ratio": float(-lam.real / w) if w > 0 else 1.0,
                "eigenvalue": [float(lam.real), float(lam.imag)], "oscillatory": bool(lam.imag > 1e-9),
                "states": names, "zero": bool(zero)}


def _deriv(mod, t, th, tab, n):
    def f(y):
        dy = np.zeros(n)
        mod.deriv(t, y, th, tab, dy)
        return dy
    return f


def check_at(model, at: float, allow_rest: bool) -> None:
    """--at within the simulated time (0, the rest state, only where a rest state is meant)."""
    t_end = default_t_end(model)
    if not (0.0 <= at if allow_rest else 0.0 < at) or at > t_end:
        raise HydroError(f"--at {at:g} s lies outside the simulated time 0 ... {t_end:g} s (metrics.t_end)",
                         model.spec.source.where(("metrics", "t_end")))


def linearize(model, values: dict, at: float = 0.0) -> Linearisation:
    """The Jacobian of the circuit at time `at` of a simulation from rest (0: the rest state)."""
    th = model.theta(values)
    tab = input_table(model, th, None)
    mod = model.integrator(True)
    check_at(model, at, allow_rest=True)
    if at == 0.0:
        y = initial_state(model, th, tab, mod)
    else:
        sol = simulate(model, at, values)
        y = sol.y[-1].copy()
    return Linearisation(at, y, jacobian(_deriv(mod, at, th, tab, model.n_states), y, model.layout.typical),
                         list(model.layout.states), th, model)


def jacobian(f, y, typical) -> np.ndarray:
    n = y.size
    a = np.zeros((n, n))
    for i in range(n):
        h = 1e-6 * max(abs(y[i]), typical[i])
        yp, ym = y.copy(), y.copy()
        yp[i] += h
        ym[i] -= h
        a[:, i] = (f(yp) - f(ym)) / (2 * h)
    return a


def frequency_response(lin: Linearisation, param: str, output: str, omegas: np.ndarray) -> np.ndarray:
    """G(jω) = C (jωI - A)⁻¹ B + D from a circuit parameter (a source's value, a command) to a
    declared output, in the output's SI unit per the parameter's SI unit."""
    model = lin.model
    lay, spec = model.layout, model.spec
    targets = lay.targets(param)
    if not targets:
        raise HydroError(f"--input {param!r} is not a parameter of the circuit (a source's value, e.g. "
                         f"'load.force', or a $parameter)", spec.source.filename)
    if spec.fixed_at_compile(param):
        raise HydroError(f"--input {param}: a frequency response cannot perturb it: {spec.fixed_at_compile(param)}",
                         spec.source.filename)
    if output not in spec.outputs:
        raise HydroError(f"--output {output!r} is not a declared output ({', '.join(spec.outputs)})",
                         spec.source.where(("outputs",)))
    mod, n = model.integrator(True), model.n_states
    tab = input_table(model, lin.theta, None)
    ref = spec.outputs[output].ref

    def run(y, th):
        dy, rec = np.zeros(n), np.zeros(max(1, len(lay.records)))
        mod.rhs(lin.t, y, th, tab, dy, rec)
        out = y[lay.state_index[ref]] if ref in lay.state_index else rec[lay.records.index(ref)]
        return dy, out

    v = lin.theta[lay.param_index[targets[0]]]
    h = 1e-6 * max(abs(v), 1e-9)
    tp, tm = model.theta({param: v + h}, base=lin.theta), model.theta({param: v - h}, base=lin.theta)
    (fp, op), (fm, om) = run(lin.y, tp), run(lin.y, tm)
    b, d = (fp - fm) / (2 * h), (op - om) / (2 * h)
    if n == 0:   # no states: the output follows the input at once, G = D at every frequency
        return np.full(omegas.size, d, dtype=complex)
    c = jacobian(lambda y: np.array([run(y, lin.theta)[1]]), lin.y, lay.typical)[0]   # ∂output/∂y
    eye = np.eye(n)
    return np.array([c @ np.linalg.solve(1j * w * eye - lin.a, b) + d for w in omegas])


DRIFTING = ("angle", "length", "integral", "position_integral")   # states that move on at an operating point


def operating_point(model, values: dict, at: float):
    """The state at which everything but the drifting states (positions, angles, integrals) is
    stationary, near time `at` of a simulation from rest: the constant-speed lowering of a crane,
    with its geometry frozen where it is at `at`. A design that oscillates has one too (unstable,
    the centre of its limit cycle): found from the mean state over the last second by Powell's
    hybrid root finder. Returns (state, the stationary states' indices, converged, the rhs y -> dy/dt)."""
    from scipy.optimize import root
    lay = model.layout
    th = model.theta(values)
    tab = input_table(model, th, None)
    sol = simulate(model, at, values)
    keep = [i for i, q in enumerate(lay.state_quantity) if q not in DRIFTING]
    typ = np.array(lay.typical)
    y_end = sol.y[-1].copy()
    start = sol.y[sol.t >= at - 1.0].mean(axis=0)
    f = _deriv(model.integrator(True), at, th, tab, model.n_states)

    def g(z):
        y = y_end.copy()
        y[keep] = z * typ[keep]
        return f(y)[keep] / typ[keep]

    r = root(g, start[keep] / typ[keep], method="hybr")
    y = y_end.copy()
    y[keep] = r.x * typ[keep]
    ok = bool(r.success) and float(np.abs(g(r.x)).max()) < 1e-6
    return y, keep, ok, f


def least_damping(model, values: dict, at: float) -> float:
    """The least damping ratio of the oscillatory modes at the operating point near `at` (NaN if
    no operating point is found; 1 if no mode oscillates). Below zero the design oscillates by itself."""
    y, keep, ok, f = operating_point(model, values, at)
    if not ok:
        return float("nan")
    a = jacobian(f, y, model.layout.typical)
    lam = np.linalg.eigvals(a[np.ix_(keep, keep)])
    osc = lam[lam.imag > 1e-9]
    return float(np.min(-osc.real / np.abs(osc))) if osc.size else 1.0


def damping_map(model, values: dict, at: float, axes: dict[str, np.ndarray], progress=None) -> dict:
    """The least damping ratio at the operating point over a grid of design variables: a screen
    beside O (eq. 31) that needs no filter, window or threshold, and says why (ζ < 0: the
    operating point itself is unstable)."""
    check_at(model, at, allow_rest=False)
    mesh = np.meshgrid(*axes.values(), indexing="ij")
    zeta = np.full(mesh[0].size, np.nan)
    for i in range(mesh[0].size):
        zeta[i] = least_damping(model, {**values, **{n: float(m.flat[i]) for n, m in zip(axes, mesh)}}, at)
        if progress:
            progress(1)
    return {"at": at, "axes": {n: v.tolist() for n, v in axes.items()},
            "least_damping_ratio": [None if not np.isfinite(z) else float(z) for z in zeta.reshape(-1)],
            "shape": list(mesh[0].shape)}
