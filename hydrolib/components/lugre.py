"""Dynamic seal friction with pre-sliding: the LuGre model (Canudas de Wit, Olsson, Åström and
Lischinsky 1995), as used for hydraulic cylinders by Yanada and Sekikawa (2008).

The contact is a bed of elastic bristles of mean deflection z [m]:
    dz/dt = v − σ0·|v|·z / g(v),     g(v) = F_c + (F_s − F_c)·exp(−(v/v_s)²)
    F = σ0·z + σ1·dz/dt + σ2·v       (the friction force, against the motion)
Sliding steadily (dz/dt = 0) it is the static Stribeck law g(v)·sign(v) + σ2·v; from rest, a
displacement x well below F_s/σ0 deflects the bristles as a spring, F ≈ σ0·x (pre-sliding), so a
reversal is a smooth turn over a fraction of a millimetre rather than a jump at v = 0. It sits on a
mechanical net beside a cylinder whose own friction is set to zero.
"""
import math

from ..component import MECHANICAL, Component, Param, Port, register, state


def lugre_rates(z, v, f_c, f_s, v_s, sigma0):
    """dz/dt [m/s] of the bristles (the equation of the module docstring)."""
    x = v / v_s
    g = f_c + (f_s - f_c) * math.exp(-x * x)
    return v - sigma0 * abs(v) * z / max(g, 1e-9)


@register
class LuGreFriction(Component):
    type = "lugre_friction"
    doc = "Dynamic seal friction with pre-sliding (LuGre): a bristle state, the Stribeck law when sliding."
    ports = (Port("mech", MECHANICAL, "the rod it rubs on", role="force"),)
    params = (
        Param("coulomb_force", "force", None, "Coulomb friction F_c, the sliding level", 0, 1e7),
        Param("static_force", "force", None, "static (breakaway) friction F_s ≥ F_c", 0, 1e7),
        Param("stribeck_speed", "velocity", 0.01, "Stribeck speed v_s, where F_s − F_c has fallen to 1/e", 1e-6, 10),
        Param("bristle_stiffness", "stiffness", 1e6, "σ0: pre-sliding stiffness (chosen: 1e6 N/m, a seal "
              "that breaks away within F_s/σ0, a few µm to tenths of a mm)", 1.0, 1e12),
        Param("bristle_damping", "damping", 1e3, "σ1: damping of the bristles (chosen: 1 kN·s/m)", 0, 1e9),
        Param("viscous_friction", "damping", 0.0, "σ2: viscous friction", 0, 1e9),
    )
    states = (state("bristle", "length", "mean bristle deflection z"),)
    kernels = (lugre_rates,)

    def validate(self):
        f_c, f_s = self.values.get("coulomb_force"), self.values.get("static_force")
        if f_c is not None and f_s is not None and f_s < f_c:
            return [("static_force", f"the static friction F_s ({f_s:g} N) is below the Coulomb level F_c ({f_c:g} N)")]
        return []

    def symbol(self, pen):
        pen.line([(-0.4, -0.15), (0.4, -0.15)])                   # a rubbing contact with its bristles
        for x in (-0.3, -0.1, 0.1, 0.3):
            pen.line([(x, -0.15), (x + 0.08, 0.1)], width=0.8)
        pen.line([(-0.4, 0.1), (0.4, 0.1)], width=2)

    def emit(self, e):
        _, v = e.motion("mech")
        z = e.state("bristle")
        dz = e.call(lugre_rates, z, v, e.th("coulomb_force"), e.th("static_force"), e.th("stribeck_speed"),
                    e.th("bristle_stiffness"))
        e.deriv("bristle", dz)
        f = e.local("force", -(e.th("bristle_stiffness") * z + e.th("bristle_damping") * dz +
                               e.th("viscous_friction") * v))
        e.force("mech", f)
        e.record("force", f, "force")
