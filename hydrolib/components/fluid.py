"""The fluid: bulk modulus (eq. 7), the orifice laminar region, entrained air, cavitation and
the oil's temperature."""
import math

from ..component import Component, Effect, Param, register
from ..expr import fn

P_ATM = 1e5


def walther_viscosity(t, t1, nu1, t2, nu2):
    """Kinematic viscosity [m²/s] at temperature t [K] by Walther's law (ASTM D341):
    log10 log10(ν + 0.7) = A - B log10 T, ν in mm²/s, through the datasheet points (t1, ν1), (t2, ν2)."""
    w1 = math.log10(math.log10(nu1 * 1e6 + 0.7))
    w2 = math.log10(math.log10(nu2 * 1e6 + 0.7))
    b = (w1 - w2) / (math.log10(t2) - math.log10(t1))
    w = w1 - b * (math.log10(t) - math.log10(t1))
    return (10.0 ** (10.0 ** w) - 0.7) * 1e-6


def temperature_factors(on, t, t_ref, c_beta, nu_ref, nu_100):
    """(β factor, Δp_t factor) of oil at t instead of t_ref (both 1 when the effect is off).

    β falls linearly with temperature, β(t) = β_ref (1 - c_β (t - t_ref)). The orifice law's laminar
    region ends at a fixed Reynolds number, Re = v d / ν with Δp ∝ ρ v², so its transition
    pressure Δp_t scales with ν²: a cold, thick oil meters laminar up to a higher pressure drop.
    """
    if on < 0.5:
        return 1.0, 1.0
    ratio = walther_viscosity(t, t_ref, nu_ref, 373.15, nu_100) / nu_ref
    return max(0.05, 1.0 - c_beta * (t - t_ref)), ratio * ratio


def effective_bulk_modulus(p, beta, air_on, x0, kappa, cav_on, p_vap, width, p_sat, alpha):
    """β_eff [Pa] of oil with free air: x0 is the air volume fraction at atmospheric pressure.

    Air compressed polytropically, V_air ∝ (p_atm/p_abs)^(1/κ); its compliance x/(κ p_abs) adds
    to the oil's (1-x)/β. p_abs is floored at 0.1 bar.
    cavitation: below the saturation pressure p_sat the dissolved air comes out: a free fraction
    α (p_sat - p)/(p_sat - p_vap), at most α at the vapour pressure, joins the entrained air (in
    equilibrium: release is taken as fast as the pressure falls, and it redissolves as it rises).
    Within `width` above the vapour pressure the oil itself gives way (vapour forms), so β_eff falls
    to a millionth and an emptying volume's pressure stops at p_vap instead of going to -190 bar (the
    oil cannot hold tension); refilled, it recovers as the vapour collapses.
    """
    b = beta
    free = x0 if air_on > 0.5 else 0.0
    if cav_on > 0.5 and p < p_sat:
        free += alpha * min(1.0, (p_sat - p) / (p_sat - p_vap))
    if free > 0.0:
        p_abs = max(p + P_ATM, 1e4)
        va = free * (P_ATM / p_abs) ** (1.0 / kappa)
        x = va / (1.0 - free + va)
        b = 1.0 / ((1.0 - x) / beta + x / (kappa * p_abs))
    if cav_on > 0.5:
        b = b * max(1e-6, min(1.0, (p - p_vap) / width))
    return b


@register
class Fluid(Component):
    type = "fluid"
    in_components = False   # the circuit's fluid: section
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
            Param("saturation_pressure", "pressure", 0.0, "below it dissolved air comes out (chosen: 0 bar gauge, "
                  "oil saturated at the tank's atmospheric pressure)", -0.9e5, 1e6, fit=False),
            Param("released_fraction", "dimensionless", 0.01, "free air fraction released at the vapour pressure "
                  "(chosen: 0.01; mineral oil dissolves about 9 % air by volume, but releases it slowly)",
                  0.0, 0.1, fit=False),
        )),
        Effect("temperature", "oil at another temperature than the one its β and Δp_t were given at", (
            Param("temperature", "temperature", 313.15, "oil temperature", 223.15, 423.15, fit=False),
            Param("reference_temperature", "temperature", 313.15, "temperature at which bulk_modulus and "
                  "laminar_pressure_drop hold (chosen: 40 °C, where ISO VG grades are rated)", 223.15, 423.15,
                  fit=False),
            Param("bulk_modulus_coefficient", "per_temperature", 0.004, "relative fall of β per kelvin (chosen: "
                  "0.4 %/K, mineral oil, 1.7 GPa at 20 °C to 1.3 GPa at 80 °C)", 0.0, 0.02, fit=False),
            Param("viscosity", "kinematic_viscosity", 46e-6, "ν at the reference temperature (chosen: ISO VG 46)",
                  1e-6, 1e-2, fit=False),
            Param("viscosity_100", "kinematic_viscosity", 6.8e-6, "ν at 100 °C (chosen: ISO VG 46, VI ≈ 100)",
                  1e-7, 1e-3, fit=False),
        ), candidate=False),)
    kernels = (effective_bulk_modulus, temperature_factors, walther_viscosity)
    assumptions = ("Constant effective bulk modulus unless the fluid's entrained_air effect is on; no cavitation "
                   "unless its cavitation effect is on (pressures may go below zero, as in the paper's Fig. 12); "
                   "the oil at the temperature its properties were given at unless its temperature effect is on "
                   "(then β and the laminar region follow the temperature; friction coefficients do not).",)

    def emit_prelude(self, e) -> dict[str, str]:
        """Lines before every component: the oil away from its reference temperature as two
        factors, computed once per call, and only where the circuit asks for it (every other
        circuit's code stays as it was). Returns which parameters they scale."""
        if "temperature" not in self.effects_on:
            return {}
        e.use(walther_viscosity)
        e.use(temperature_factors)
        args = [e.fluid_th(n) for n in (
            "temperature.on", "temperature.temperature", "temperature.reference_temperature",
            "temperature.bulk_modulus_coefficient", "temperature.viscosity", "temperature.viscosity_100")]
        e.lines.append("# the oil at its temperature (fluid effect `temperature`)")
        e.assign(("beta_factor", "dpt_factor"), fn.kernel("temperature_factors", *args))
        return {"bulk_modulus": "beta_factor", "laminar_pressure_drop": "dpt_factor"}

    def bulk_modulus_at(self, e, p, bulk=None):
        """β_eff at the pressure p (an expression), with entrained air and cavitation (eq. 7), of
        a liquid whose modulus is `bulk` (by default the oil's at its temperature)."""
        e.use(effective_bulk_modulus)
        args = [e.fluid("bulk_modulus") if bulk is None else bulk] + [e.fluid_th(n) for n in (
            "entrained_air.on", "entrained_air.air_fraction", "entrained_air.polytropic_exponent", "cavitation.on",
            "cavitation.vapour_pressure", "cavitation.width", "cavitation.saturation_pressure",
            "cavitation.released_fraction")]
        return fn.kernel("effective_bulk_modulus", p, *args)

    def validate(self):
        if "temperature" in self.effects_on and self.values.get("temperature.viscosity_100", 0) >= \
                self.values.get("temperature.viscosity", 1):
            return [("temperature.viscosity_100", "the oil's viscosity at 100 °C must be below its viscosity at the "
                     "reference temperature")]
        return []
