"""Probes of the calibration's response surface."""
