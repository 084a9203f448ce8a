"""Running a compiled circuit: initial state, inputs from data, the integrator, named results."""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import HydroError, SolverError
from ..compile.model import CompiledModel
from ..component import hook
from ..units import to_si

STATUS = {1: "the step size fell below its floor", 2: "the iteration matrix became singular",
          3: "the step limit was reached"}


@dataclass
class SolverOptions:
    # bench/: max |Δp2| ≤ 0.061 bar at ψ = 1.5 over rtol ±10 % (1e-5 gave up to 0.115), O within 0.01 %
    rtol: float = 5e-6
    h_max: float = 0.05          # [s] so that no input feature is stepped over
    max_steps: int | None = None  # None: 2e6, or 4·t_end/h_max for a long quiet run
    output_rate: float = 1000.0  # [Hz] uniform output grid
    compiled: bool = True
    atol_scale: float = 1.0      # every state's absolute tolerance times this (a convergence check: 0.1)


def solver_options(model, **kw) -> SolverOptions:
    """SolverOptions as the circuit's `solver:` section sets them (rtol, output_rate, h_max), with
    `kw` over them (a command's --output-rate; None leaves the circuit's)."""
    given = {k: v for k, v in model.spec.solver.items() if k in ("rtol", "output_rate", "h_max")}
    return SolverOptions(**{**given, **{k: v for k, v in kw.items() if v is not None}})


@dataclass
class Solution:
    """Uniformly sampled results; index by state, recorded quantity, or declared input/output name."""
    model: CompiledModel
    t: np.ndarray
    y: np.ndarray
    rec: np.ndarray
    theta: np.ndarray
    stats: dict = field(default_factory=dict)
    kept: dict | None = None    # only these signals (simulate_batch's keep); y and rec are then None

    def __getitem__(self, name: str) -> np.ndarray:
        return self.read(name)

    def read(self, name: str, a: int = 0, b: int | None = None) -> np.ndarray:
        """Rows a..b of a signal (all of them by default); a stored run reads only those."""
        lay = self.model.layout
        spec = self.model.spec
        if name in spec.outputs:
            name = spec.outputs[name].ref
        elif name in spec.inputs:
            name = spec.inputs[name].ref
        if self.kept is not None:
            if name not in self.kept:
                raise KeyError(f"signal '{name}' was not kept in this batch result")
            return self.kept[name][a:b]
        if name in lay.state_index:
            return _rows(self.y, lay.state_index[name], a, b)
        if name in lay.records:
            return _rows(self.rec, lay.records.index(name), a, b)
        raise KeyError(f"no signal '{name}' in the results")

    def as_records(self) -> np.ndarray:
        """Time, the declared outputs and every state (or what a batch kept) as one numpy structured
        array in SI, fields named by signal: `rec["p2"]`, `rec["piston_side.p"]`."""
        names = list(self.kept) if self.kept is not None else \
            [*self.model.spec.outputs, *self.model.layout.states]
        names = list(dict.fromkeys(["time", *names]))
        out = np.zeros(self.t.size, dtype=[(n, float) for n in names])
        for n in names:
            out[n] = self.t if n == "time" else self[n]
        return out

    def names(self) -> list[str]:
        if self.kept is not None:
            return list(self.kept)
        return list(self.model.layout.states) + list(self.model.layout.records)


def _rows(table, j: int, a: int, b: int | None) -> np.ndarray:
    """Column j, rows a..b, of an array or of a stored run's columns (solve/stored.py)."""
    if isinstance(table, np.ndarray):
        return table[a:b, j]
    return table.column(j, a, b)


def default_t_end(model: CompiledModel) -> float:
    """The circuit's `metrics: {t_end: ...}`; without one, an error naming the file (no silent 25 s)."""
    spec = model.spec
    sec = spec.sections.get("metrics") or {}
    if not isinstance(sec, dict) or "t_end" not in sec:
        raise HydroError("no simulated time: declare 'metrics: {t_end: 10 s}' in the circuit or give --t-end",
                         spec.source.filename)
    try:
        t_end = to_si(sec["t_end"], "time")
    except ValueError as exc:
        raise spec.source.error(("metrics", "t_end"), str(exc)) from None
    if not 0 < t_end <= 1e5:
        raise spec.source.error(("metrics", "t_end"), f"t_end must be a positive time up to 1e5 s, got {t_end:g} s")
    return t_end


def lookup_row(t: np.ndarray) -> np.ndarray:
    """Row 1 of an input table over the sample times t: for each of n equal cells of the span, the
    last sample at or before the cell's start, where smooth_laws.table_bracket begins its walk."""
    n = t.size
    starts = t[0] + (t[-1] - t[0]) * np.arange(n) / n
    return np.clip(np.searchsorted(t, starts, side="right") - 1, 0, max(n - 2, 0)).astype(float)


def input_table(model: CompiledModel, th: np.ndarray, data: dict | None, table=None) -> np.ndarray:
    """tab[0] = time, tab[1] its lookup index, tab[row] = each input; sets the input flags in th for
    the inputs given. `table`: the table these data already made (a calibration's experiments keep
    theirs: remade for every one of thousands of fits, it cost a tenth of the seal calibration)."""
    inputs = model.layout.inputs
    if not data:
        tab = np.zeros((len(inputs) + 2, 2))
        tab[0] = [0.0, 1.0]
        return tab
    names = [n for n in data if n in inputs]
    for name in names:
        th[inputs[name][1]] = 1.0
    if table is not None:
        return table
    t = np.asarray(data[names[0]][0], float)
    tab = np.zeros((len(inputs) + 2, t.size))
    tab[0] = t
    tab[1] = lookup_row(t)
    for name in names:
        tn, v = (np.asarray(a, float) for a in data[name])
        ok = np.isfinite(v)
        tab[inputs[name][0]] = np.interp(t, tn[ok], v[ok])
    return tab


# The solve stage's hooks on a component (component.hook), each optional:
#   initial(value)   initial values of its internal states, given value(name) of its parameters
#                    (by default every state at 0)
#   velocity_state   a mechanism's velocity state, which `initial: hold` keeps at rest ("" if none)
def initial_values(comp, value) -> dict[str, float]:
    own = hook(comp, "initial")
    return own(value) if own is not None else {s.name: 0.0 for s in comp.states}


def initial_state(model: CompiledModel, th: np.ndarray, tab: np.ndarray, module) -> np.ndarray:
    lay, spec = model.layout, model.spec
    y0 = np.zeros(model.n_states)
    for comp in spec.components.values():
        for k, v in initial_values(comp, model.component_value(th, comp.name)).items():
            y0[lay.state_index[f"{comp.name}.{k}"]] = v
    hold = []
    for net, value in spec.sections.get("initial", {}).items():
        key = f"{net}.p"
        if key not in lay.state_index:
            raise spec.source.error(("initial", net), f"'{net}' is not a net with a pressure state")
        if value == "hold":
            hold.append(lay.state_index[key])
        else:
            try:
                y0[lay.state_index[key]] = to_si(value, "pressure")
            except ValueError as exc:
                raise spec.source.error(("initial", net), str(exc)) from None
    if hold:
        _hold(model, y0, th, tab, module, hold)
    return y0


def mechanism_velocities(model) -> list[int]:
    """The state index of every mechanism's velocity: what `initial: hold` keeps at rest."""
    lay = model.layout
    return [lay.state_index[f"{c.name}.{hook(c, 'velocity_state')}"] for c in model.spec.components.values()
            if hook(c, "velocity_state")]


def _hold(model, y0, th, tab, module, hold):
    """Pressures of the `hold` nets that keep every mechanism at rest (linear: two calls suffice)."""
    lay = model.layout
    acc = mechanism_velocities(model)
    if len(acc) != len(hold):
        raise model.spec.source.error(("initial",), f"'hold' needs one held net per mechanism ({len(acc)} "
                                      f"mechanisms, {len(hold)} nets)")
    dy, rec = np.zeros(model.n_states), np.zeros(max(1, len(lay.records)))

    def residual(p):
        y0[hold] = p
        module.rhs(0.0, y0, th, tab, dy, rec)
        return dy[acc].copy()

    p0 = np.full(len(hold), 1e6)
    r0 = residual(p0)
    jac = np.array([(residual(p0 + 1e5 * np.eye(len(hold))[j]) - r0) / 1e5 for j in range(len(hold))]).T
    dead = [lay.states[hold[j]] for j in range(len(hold)) if not np.any(jac[:, j])]
    if dead or not np.all(np.isfinite(jac)) or np.linalg.cond(jac) > 1e12:
        nets = ", ".join(s.removesuffix(".p") for s in (dead or [lay.states[i] for i in hold]))
        raise model.spec.source.error(("initial",), f"'hold': the pressure of {nets} does not hold any mechanism "
                                      "(no actuator turns it into a force or torque: a port pair on one net, "
                                      "or the mechanism driven elsewhere); give the net a pressure instead")
    y0[hold] = p0 - np.linalg.solve(jac, r0)


def check_theta(model: CompiledModel, th: np.ndarray) -> None:
    """Before running: every parameter finite and inside its declared range, named if not (a
    solver failure would otherwise be the first sign, far from its cause)."""
    lay = model.layout
    bad = np.nonzero(~np.isfinite(th))[0]
    if bad.size:
        raise HydroError(f"parameter {lay.theta_names[bad[0]]} is {th[bad[0]]}: not a number to simulate with",
                         model.spec.source.filename)
    for name, p in lay.params.items():
        x = th[lay.param_index[name]]
        if not p.lo <= x <= p.hi:
            raise HydroError(f"parameter {name} = {x:g} is outside its range [{p.lo:g}, {p.hi:g}] (SI)",
                             model.spec.source.filename)


def step_limit(opt: SolverOptions, t_end: float) -> int:
    """The step budget: as given, or 2e6 and at least 4·t_end/h_max (a long quiet run needs them)."""
    return opt.max_steps if opt.max_steps is not None else max(2_000_000, int(4 * t_end / opt.h_max))


MAX_SAMPLES = 5_000_000   # output points: 5e6 × (states + records) doubles is already ~2 GB for a crane


def _grid(model: CompiledModel, t_end: float, opt: SolverOptions, t_out=None):
    """The output times (uniform, or the given ones from t = 0) and the per-state tolerances.
    A long run is sampled more coarsely rather than filling the memory (and says so)."""
    if t_out is None:
        rate = opt.output_rate
        if t_end * rate > MAX_SAMPLES:
            import warnings
            from ..errors import HydroWarning
            rate = MAX_SAMPLES / t_end
            warnings.warn(HydroWarning(f"{t_end:g} s at {opt.output_rate:g} Hz would be {t_end * opt.output_rate:.3g} "
                                       f"output samples; writing {rate:.3g} Hz instead"))
        t_out = np.linspace(0.0, t_end, int(round(t_end * rate)) + 1)
    else:
        t_out = np.asarray(t_out, float)
        t_out = t_out if t_out[0] == 0.0 else np.concatenate([[0.0], t_out])
    return t_out, np.array(model.layout.atol) * opt.atol_scale, np.array(model.layout.typical)


def simulate(model: CompiledModel, t_end: float | None = None, values: dict | None = None,
             theta: np.ndarray | None = None, data: dict | None = None,
             options: SolverOptions | None = None, progress=None, t_out=None, table=None) -> Solution:
    """Integrate the circuit from rest. `values` sets circuit parameters (SI); `data` maps input
    names to (t, value) arrays that drive them (`table`: the input table they made before);
    `t_out` (optional) are the output times, e.g. a data file's sample times (exact, no
    interpolation between grids)."""
    opt = options or solver_options(model)
    th = model.theta(values, base=theta)
    check_theta(model, th)
    tab = input_table(model, th, data, table)
    t_end = default_t_end(model) if t_end is None else t_end
    mod = model.integrator(opt.compiled)
    y0 = initial_state(model, th, tab, mod)
    t_out, atol, typ = _grid(model, t_end, opt, t_out)
    if t_out.size * (model.n_states + len(model.layout.records)) > STREAM_VALUES:
        return _simulate_stored(model, mod, y0, th, tab, t_out, atol, typ, opt, t_end, progress)
    max_steps = step_limit(opt, t_end)
    y_out = np.zeros((t_out.size, model.n_states))
    totals, y_last = np.zeros(4), y0.copy()
    # chunks only to report progress: each continues with the last step size (a new Jacobian only)
    edges = np.linspace(0, t_out.size - 1, 26 if progress else 2).astype(int)
    stats = np.zeros(6)
    load_s = model.take_load_time() + warm_up(mod, y0, th, tab, atol, typ, opt)
    wall = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        y_out[a] = y_last
        t0 = time.perf_counter()
        status = mod.integrate(y_last.copy(), th, tab, t_out[a:b + 1], opt.rtol, atol, typ, opt.h_max,
                               max_steps, y_out[a:b + 1], stats, y_last)
        wall += time.perf_counter() - t0
        totals += stats[:4]
        if status != 0:
            raise SolverError(failure_message(model, status, stats[4], y_last, th, tab, mod))
        if progress:
            progress(t_out[b])
    rec = np.zeros((t_out.size, max(1, len(model.layout.records))))
    mod.observe(t_out, y_out, th, tab, rec)
    return Solution(model, t_out, y_out, rec, th, _run_info(mod, totals, wall, load_s, opt))


def _run_info(mod, totals, wall, load_s, opt, **extra) -> dict:
    """A finished run's solver statistics (summary.json's `solver`)."""
    return {"method": f"RODAS4 ({_backend(mod)})", "rhs_evals": int(totals[0]), "jacobians": int(totals[1]),
            "steps": int(totals[2]), "rejected": int(totals[3]), "wall_s": wall, "load_s": load_s,
            "success": True, "rtol": opt.rtol, **extra}


STREAM_VALUES = 20_000_000   # (chosen) beyond 160 MB of results a run goes to disk (solve/stored.py)


def _simulate_stored(model, mod, y0, th, tab, t_out, atol, typ, opt, t_end, progress) -> Solution:
    """simulate() for a run too long to hold: CHUNK_ROWS at a time integrated, observed and
    appended to a folder of columns; the Solution reads them from there."""
    from .stored import CHUNK_ROWS, DiskColumns, remove_with, run_folder
    folder = run_folder()
    (folder / "y").mkdir()
    (folder / "rec").mkdir()
    ys = DiskColumns(model.n_states, folder / "y")
    recs = DiskColumns(max(1, len(model.layout.records)), folder / "rec")
    max_steps, stats, totals, y_last = step_limit(opt, t_end), np.zeros(6), np.zeros(4), y0.copy()
    load_s, wall = model.take_load_time() + warm_up(mod, y0, th, tab, atol, typ, opt), 0.0
    ys.append(y0[None, :])
    recs.append(_observed(mod, t_out[:1], y0[None, :].copy(), th, tab, recs.n_cols))
    for a in range(0, t_out.size - 1, CHUNK_ROWS):
        b = min(a + CHUNK_ROWS, t_out.size - 1)
        block = np.zeros((b - a + 1, model.n_states))
        t0 = time.perf_counter()
        status = mod.integrate(y_last.copy(), th, tab, t_out[a:b + 1], opt.rtol, atol, typ, opt.h_max,
                               max_steps, block, stats, y_last)
        wall += time.perf_counter() - t0
        totals += stats[:4]
        if status != 0:
            ys.close(), recs.close()
            raise SolverError(failure_message(model, status, stats[4], y_last, th, tab, mod))
        ys.append(block[1:])
        recs.append(_observed(mod, t_out[a + 1:b + 1], block[1:].copy(), th, tab, recs.n_cols))
        if progress:
            progress(t_out[b])
    ys.close(), recs.close()
    sol = Solution(model, t_out, ys, recs, th, _run_info(mod, totals, wall, load_s, opt, stored=True))
    remove_with(sol, folder)
    return sol


def _observed(mod, t, y, th, tab, n_rec) -> np.ndarray:
    rec = np.zeros((t.size, n_rec))
    mod.observe(t, y, th, tab, rec)
    return rec


def _backend(mod) -> str:
    return "C" if mod.__name__ == "hydro_c" else "numba" if mod.__name__.endswith("nb") else "python"


def warm_up(mod, y0, th, tab, atol, typ, opt) -> float:
    """Compile (or load from the disk cache) before timing, and say how long that took [s]."""
    if not hasattr(mod.integrate, "signatures") or mod.integrate.signatures:
        return 0.0
    t0 = time.perf_counter()
    mod.integrate(y0.copy(), th, tab, np.array([0.0, 1e-6]), opt.rtol, atol, typ, opt.h_max, 10,
                  np.zeros((2, y0.size)), np.zeros(6), np.zeros(y0.size))
    mod.observe(np.array([0.0]), y0[None, :].copy(), th, tab, np.zeros((1, max(1, mod.N_REC))))
    return time.perf_counter() - t0


def failure_message(model, status, t, y, th, tab, mod) -> str:
    lay = model.layout
    dy, rec = np.zeros(model.n_states), np.zeros(max(1, len(lay.records)))
    mod.rhs(t, y, th, tab, dy, rec)
    score = np.where(np.isfinite(y) & np.isfinite(dy), np.abs(dy) / np.array(lay.typical), np.inf)
    worst = [lay.states[i] for i in np.argsort(-score)[:3]]
    state = ", ".join(f"{n} = {y[lay.state_index[n]]:.4g}" for n in worst)
    return f"solver failed at t = {t:.6g} s: {STATUS.get(status, 'unknown failure')}; fastest-changing states: {state}"


_WORKERS: list[int | None] = [None]


def set_workers(n: int | None) -> None:
    """At most n parallel lanes in a batch (None: every core); a prange over n lanes keeps numba
    to n threads as well."""
    _WORKERS[0] = n


def _lanes(b: int, mod) -> int:
    """Parallel lanes for a batch of b runs: the cores (or set_workers) for the C library, the numba
    threads in use for numba (1 for plain Python)."""
    if b <= 1:      # one run has one lane, whatever the cores (a fit's every step: no os.cpu_count)
        return 1
    if mod.__name__ == "hydro_c":
        return max(1, min(b, _WORKERS[0] or os.cpu_count() or 1))
    if not mod.__name__.endswith("nb"):
        return 1
    import numba
    return max(1, min(b, _WORKERS[0] or numba.get_num_threads(), numba.get_num_threads()))


def simulate_batch(model: CompiledModel, values_list: list[dict] | None = None, t_end: float | None = None,
                   options: SolverOptions | None = None, thetas: np.ndarray | None = None,
                   data: dict | None = None, t_out=None, keep=None, chunk: int = 16, table=None) -> list[Solution]:
    """Many parameter sets (values, or whole thetas) at once, in parallel on all cores (numba
    prange, one compiled call per chunk of runs), all driven by the same `data`.

    `keep` (signal names) keeps only those columns of each result: the 112 crane designs of a grid
    map hold 25 001 samples of 60 signals each, 1.3 GB in full, a few MB kept. Runs go in chunks of
    `chunk`, so the full arrays of one chunk at a time are ever alive.
    A set whose integration fails gives None in its place (the caller decides what that costs).
    """
    opt = options or solver_options(model)
    mod = model.integrator(True)
    t_end = default_t_end(model) if t_end is None else t_end
    thetas = np.array([model.theta(v) for v in values_list]) if thetas is None else np.array(thetas, float)
    th0 = thetas[0].copy()
    tab = input_table(model, th0, data, table)          # sets the input flags of the data given
    flags = [f for _, f in model.layout.inputs.values()]
    thetas[:, flags] = th0[flags]
    t_out, atol, typ = _grid(model, t_end, opt, t_out)
    columns = None if keep is None else _columns(model, keep)
    sols = []
    for a in range(0, len(thetas), max(1, chunk)):
        sols += _batch_chunk(model, mod, thetas[a:a + chunk], tab, t_out, atol, typ, opt, t_end, columns)
    return sols


def _columns(model, keep) -> tuple[list[int], list[int], list[str], list[str]]:
    """(state indices, record indices, state names, record names) of the signals to keep."""
    lay, spec = model.layout, model.spec
    refs = [spec.outputs[k].ref if k in spec.outputs else spec.inputs[k].ref if k in spec.inputs else k for k in keep]
    states = [r for r in dict.fromkeys(refs) if r in lay.state_index]
    records = [r for r in dict.fromkeys(refs) if r not in lay.state_index and r in lay.records]
    missing = [k for k, r in zip(keep, refs) if r not in lay.state_index and r not in lay.records]
    if missing:
        raise KeyError(f"no signal {missing[0]!r} in the results")
    return [lay.state_index[r] for r in states], [lay.records.index(r) for r in records], states, records


def _batch_chunk(model, mod, thetas, tab, t_out, atol, typ, opt, t_end, columns) -> list:
    y0s = np.array([initial_state(model, th, tab, mod) for th in thetas])
    n, b = model.n_states, len(thetas)
    y_outs, stats, y_lasts = np.zeros((b, t_out.size, n)), np.zeros((b, 6)), np.zeros((b, n))
    status = np.zeros(b, np.int64)
    t0 = time.perf_counter()
    lanes = _lanes(b, mod)
    if n:   # a model without states (the seal bench) has nothing to integrate: its outputs are records
        mod.integrate_batch(y0s, thetas, tab, t_out, opt.rtol, atol, typ, opt.h_max, step_limit(opt, t_end),
                            y_outs, stats, y_lasts, status, lanes)
    # every record, or only those kept (none where the kept signals are states)
    cols = list(range(len(model.layout.records))) if columns is None else columns[1]
    recs = np.zeros((b, t_out.size, max(1, len(cols)) if columns is None else len(cols)))
    if cols:
        only = columns is not None and set(cols) <= set(model.layout.output_records)
        mod.observe_cols_batch(t_out, y_outs, thetas, tab, np.array(cols, float), recs, lanes, only)
    wall = time.perf_counter() - t0
    sols = []
    for i in range(b):
        if status[i] != 0:
            sols.append(None)
            continue
        info = {"method": f"RODAS4 ({_backend(mod)}, batch)", "rhs_evals": int(stats[i, 0]), "steps": int(stats[i, 2]),
                "rejected": int(stats[i, 3]), "wall_s": wall / b, "batch_wall_s": wall, "success": True}
        if columns is None:
            sols.append(Solution(model, t_out, y_outs[i], recs[i], thetas[i], info))
        else:
            si, ri, sn, rn = columns
            kept = {**dict(zip(sn, y_outs[i][:, si].T.copy())), **dict(zip(rn, recs[i].T.copy()))}
            sols.append(Solution(model, t_out, None, None, thetas[i], info, kept))
    return sols
