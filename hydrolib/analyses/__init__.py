"""Stage 4, analyses: what the commands ask of a circuit (sizing, metrics, linearisation, robustness, optimisation, calibration)."""
