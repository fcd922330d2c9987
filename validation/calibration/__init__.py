"""Calibration runs of the Barun dolomite and the reports made from them."""
