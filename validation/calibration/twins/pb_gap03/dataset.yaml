name: twin-pb-gap03
rock: rocklab twin pb_gap03
source: rocklab parallel_bond material at fast fidelity, packing seeds 101, 102, 103 (validation/calibration/twins)
density_kg_m3: 2950.0
specimen_sizes:
  width_mm: 16.0
  length_mm: 32.0
  diameter_mm: 20.0
properties:
  ucs_mpa: 168.32641507228735
  tensile_strength_mpa: 27.53846225525861
  young_gpa: 26.33433622585945
  poisson: 0.32137050663850303
  friction_angle_deg: 35.45183492485509
  cohesion_mpa: 44.47606359970515
