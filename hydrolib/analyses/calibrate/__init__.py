"""Calibration against measured data: compare, fit, analyse the residual, select missing effects."""
