"""Validation of ``rocklab diagnose``: power, thresholds, engine data and real rocks."""
