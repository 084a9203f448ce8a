"""Pressure-controlled valves: the check valve (eq. 12) and the counterbalance valve (eq. 13)."""
from ..component import HYDRAULIC, Component, Effect, Param, Port, register, state
from ..regularize import clip01, follow_band, signed_sqrt


def check_valve_flow(p_in, p_out, p_cr, k_s, cv, dp_t):
    """Q [m^3/s] in→out; opening ξ = (p_in - p_out - p_cr)/k_s clipped to [0, 1] (eq. 12)."""
    dp = p_in - p_out
    return clip01((dp - p_cr) / k_s) * cv * signed_sqrt(dp, dp_t)


def cbv_flow(p_load, p_valve, p_pilot, psi, p_cr, k_s, cv, dp_t, ff_on, ff_gain, hy_on, hy_band, hy_tau, xi_mem):
    """CBV flow load→valve [m^3/s], opening ξ and d(ξ_mem)/dt (eq. 13, with optional effects).

    flow_force: the balance p_load + ψ·p_pilot - p_cr = ξ·(k_s + K_f·Δp), solved for ξ, so a
    steady flow force proportional to ξ·Δp closes the valve.
    hysteresis: spool friction as a play (backlash) operator on the *unclipped* balance b: the
    spool moves only when b leaves ±band/2 around it, and the seat and the stop bound it to [0, 1].
    Played on the clipped opening instead, a closed valve would stay open by band/2 (the leak of
    issue 12); on the unclipped balance a valve whose balance is below -band/2 is shut and one
    above 1 + band/2 is fully open, whatever the band. hy_tau: a short lag of the freed spool.
    """
    dp = p_load - p_valve
    stiffness = k_s + ff_on * ff_gain * max(dp, 0.0)
    balance = (p_load + psi * p_pilot - p_cr) / stiffness
    xi = clip01(balance)
    d_mem = 0.0
    if hy_on > 0.5:
        xi = clip01(xi_mem)
        d_mem = (clip01(follow_band(balance, xi_mem, hy_band / stiffness)) - xi_mem) / hy_tau
    return xi * cv * signed_sqrt(dp, dp_t), xi, d_mem


@register
class CheckValve(Component):
    type = "check_valve"
    doc = "Spring-loaded check valve, opening linear in the pressure above cracking (eq. 12)."
    ports = (Port("inlet", HYDRAULIC, "free-flow inlet"), Port("outlet", HYDRAULIC, "outlet"))
    params = (
        Param("crack_pressure", "pressure", None, "cracking pressure p_cr,cv (eq. 12)", 0, 1e8, "sizing"),
        Param("spring_stiffness", "pressure", 1e5, "normalised spring stiffness k_s,cv (eq. 12)", 1.0, 1e9),
        Param("flow_coefficient", "flow_coefficient", None, "Cv fully open (eq. 4-6)", 0, 1e-2, "sizing"),
    )
    datasheet = {"flow_coefficient": ("nominal_flow", "nominal_pressure_drop")}
    kernels = (check_valve_flow,)

    def emit(self, e):
        q = e.call(check_valve_flow, e.p("inlet"), e.p("outlet"), e.th("crack_pressure"),
                   e.th("spring_stiffness"), e.th("flow_coefficient"), e.dp_t())
        e.flow("inlet", f"-{q}")
        e.flow("outlet", q)
        e.record("flow", q, "flow")


@register
class CounterbalanceValve(Component):
    type = "counterbalance_valve"
    doc = "Pilot-assisted relief valve load→valve with its check valve valve→load (eq. 12-13)."
    ports = (
        Port("load", HYDRAULIC, "cylinder port (p2 in the paper)"),
        Port("valve", HYDRAULIC, "directional-valve port (p1)"),
        Port("pilot", HYDRAULIC, "pilot port (p3), no flow"),
    )
    params = (
        Param("pilot_ratio", "dimensionless", None, "pilot area ratio ψ (eq. 13, 25)", 0, 50, "sizing"),
        Param("crack_pressure", "pressure", None, "cracking pressure p_cr,cbv (eq. 13, 22)", 0, 1e9, "sizing"),
        Param("spring_stiffness", "pressure", None, "normalised spring stiffness k_s,cbv (eq. 13)", 1.0, 1e10),
        Param("flow_coefficient", "flow_coefficient", None, "Cv fully open (eq. 4-6)", 0, 1e-2, "sizing"),
        Param("check_crack_pressure", "pressure", 2e5, "check valve cracking p_cr,cv (eq. 12)", 0, 1e8),
        Param("check_spring_stiffness", "pressure", 1e5, "check valve k_s,cv (eq. 12)", 1.0, 1e9),
        Param("check_flow_coefficient", "flow_coefficient", None, "check valve Cv (eq. 12)", 0, 1e-2),
    )
    datasheet = {"flow_coefficient": ("nominal_flow", "nominal_pressure_drop")}
    states = (state("opening_memory", "dimensionless", "spool opening held by friction (hysteresis)"),)
    effects = (
        Effect("flow_force", "steady flow force closing the valve as flow and pressure drop grow",
               (Param("gain", "dimensionless", 0.1, "flow-force gain K_f: closing force per ξ·Δp, "
                      "relative to the spring's", 0.0, 5.0),)),
        Effect("hysteresis", "spool friction: the opening follows the pressure balance only "
               "after it changes by more than a band",
               (Param("band", "pressure", 10e5, "friction band in pilot-balance pressure", 0.0, 1e8),
                Param("time_constant", "time", 0.005, "lag of the freed spool (chosen: 5 ms)", 1e-4, 1.0,
                      fit=False))),
    )
    kernels = (check_valve_flow, cbv_flow)

    def emit(self, e):
        # the memory is passed times its switch (1.0 * y when on), which the kernel ignores when
        # off anyway: so the Jacobian's pattern (sparsity.py) knows that it matters only when on
        q, xi, d_mem = e.call(
            cbv_flow, e.p("load"), e.p("valve"), e.p("pilot"), e.th("pilot_ratio"),
            e.th("crack_pressure"), e.th("spring_stiffness"), e.th("flow_coefficient"), e.dp_t(),
            e.on("flow_force"), e.th("flow_force.gain"), e.on("hysteresis"), e.th("hysteresis.band"),
            e.th("hysteresis.time_constant"), f"{e.on('hysteresis')} * {e.state('opening_memory')}", n=3)
        q_cv = e.call(check_valve_flow, e.p("valve"), e.p("load"), e.th("check_crack_pressure"),
                      e.th("check_spring_stiffness"), e.th("check_flow_coefficient"), e.dp_t())
        e.flow("load", f"{q_cv} - {q}")
        e.flow("valve", f"{q} - {q_cv}")
        e.deriv("opening_memory", d_mem)
        e.record("opening", xi, "dimensionless")
        e.record("flow", q, "flow")
        e.record("check_flow", q_cv, "flow")
