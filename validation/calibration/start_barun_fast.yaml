# Starting point of `rocklab calibrate ... --start` for the Barun dolomite at fast fidelity.
# From the earlier run (validation/calibration/barun_fast, first version: K_sigma capped at 5,
# UCS/TS 12-15) and two measured probes at fast fidelity, seeds 1-2, 2026-12-13:
#   K_sigma 5.0: UCS 176.8 MPa, TS 14.75 MPa, UCS/TS 12.0, E 24.9 GPa
#   K_sigma 1.0: UCS  78.2 MPa, TS  3.04 MPa, UCS/TS 25.8, E 18.3 GPa
# (phi_bar 89 deg: a tensile bond loses its shear strength c - sigma tan(phi), so a weaker
# cohesion lowers TS more than UCS). Log-interpolating UCS/TS to the measured 20.4 gives
# K_sigma = 1.64; bond strength and moduli are scaled to the targets from the two probes.
schema_version: 1
name: barun-calibration-start
material:
  model: parallel_bond
  emod_gpa: 27.0
  pb_emod_gpa: 16.2
  kratio: 1.0
  pb_kratio: 1.0
  pb_tensile_mpa: 480.0
  strength_ratio: 1.64
  friction: 0.5
  pb_friction_angle_deg: 89.0
  pb_radius_multiplier: 1.0
