"""The fluid: bulk modulus (eq. 7), the orifice laminar region, and entrained air."""
from ..component import Component, Effect, Param, register

P_ATM = 1e5


def effective_bulk_modulus(p, beta, air_on, x0, kappa, cav_on, p_vap, width):
    """β_eff [Pa] of oil with free air: x0 is the air volume fraction at atmospheric pressure.

    Air compressed polytropically, V_air ∝ (p_atm/p_abs)^(1/κ); its compliance x/(κ p_abs) adds
    to the oil's (1-x)/β. p_abs is floored at 0.1 bar.
    cavitation: within `width` above the vapour pressure the oil gives way (vapour forms), so
    β_eff falls to a millionth and an emptying volume's pressure stops at p_vap instead of going
    to -190 bar (the oil cannot hold tension); refilled, it recovers as the vapour collapses.
    """
    b = beta
    if air_on > 0.5:
        p_abs = max(p + P_ATM, 1e4)
        va = x0 * (P_ATM / p_abs) ** (1.0 / kappa)
        x = va / (1.0 - x0 + va)
        b = 1.0 / ((1.0 - x) / beta + x / (kappa * p_abs))
    if cav_on > 0.5:
        b = b * max(1e-6, min(1.0, (p - p_vap) / width))
    return b


@register
class Fluid(Component):
    type = "fluid"
    doc = "The hydraulic oil, one per circuit (the `fluid:` section)."
    params = (
        Param("bulk_modulus", "pressure", 1e9, "effective bulk modulus β (eq. 7, 10-11)", 1e6, 1e11),
        Param("laminar_pressure_drop", "pressure", 0.2e5, "Δp_t of the orifice law's laminar region", 1.0, 1e7),
        Param("density", "density", 870.0, "density ρ (eq. 5)", 100, 3000),
    )
    effects = (Effect("entrained_air", "free air that lowers the effective bulk modulus at low pressure", (
        Param("air_fraction", "dimensionless", 0.01, "air volume fraction at atmospheric pressure", 0.0, 0.3),
        Param("polytropic_exponent", "dimensionless", 1.4, "κ of the air (1 isothermal, 1.4 adiabatic)", 1.0, 1.4,
              fit=False),
    ), reveal="step the pressure at low and at high level (air softens the oil only at low pressure)"),
        Effect("cavitation", "the oil cannot hold tension: below the vapour pressure it vaporises", (
            Param("vapour_pressure", "pressure", -0.97e5, "vapour pressure, gauge (chosen: -0.97 bar, 0.03 bar "
                  "absolute, a mineral oil with dissolved air)", -1e5, 0.0, fit=False),
            Param("width", "pressure", 0.2e5, "transition above it over which the oil gives way (chosen: 0.2 bar)",
                  1e3, 1e6, fit=False),
        )),)
    kernels = (effective_bulk_modulus,)
    assumptions = ("Constant effective bulk modulus unless the fluid's entrained_air effect is on; no cavitation "
                   "model (pressures may go below zero, as in the paper's Fig. 12).",)
