"""The integrator's error weights (solve/rodas.py's error_norm): what each state stores per unit."""
from __future__ import annotations

from ..expr import Expr
from .names import annotate, index_names


def error_weights_source(spec, e) -> list[str]:
    """error_weights(y, th, w): per state, how much more it stores per unit than at rest, for the
    integrator's error norm (solve/rodas.py). A pressure stores β/β_eff(p) times the volume per
    pascal of liquid oil (1 exactly while the fluid's air and cavitation are off, x / x in IEEE);
    every other state 1."""
    # annotated: a circuit with no pressure state reads neither y nor th, and they stay arrays
    lines = ["@jit", "def error_weights(y: np.ndarray, th: np.ndarray, w: np.ndarray):", "    for i in range(N_STATES):",
             "        w[i] = 1.0"]
    beta = e.fluid_th("bulk_modulus")
    for k, q in enumerate(e.layout.state_quantity):
        if q == "pressure":
            stiff = spec.fluid.bulk_modulus_at(e, Expr.item("y", k), bulk=beta)
            lines.append("    " + annotate(f"w[{k}] = {beta} / {stiff}", index_names(e.layout)))
    return lines + [""]
