# A tiny study (a few seconds per run): 2 x 2 full factorial on the bond tensile strength and the
# particle modulus, on a 10 x 20 mm rectangle and a 10 mm disk (UCS + Brazilian only).
#   rocklab study run specs/study_smoke.yaml --out /tmp/smoke --workers 2
# The base run spec is inline here; a file works the same: `base_spec: some_run_spec.yaml`
# (relative to this file).
schema_version: 1
name: study-smoke
description: "2x2 full factorial (pb_tensile_mpa x emod_gpa) on tiny specimens"
base:
  schema_version: 1
  name: study-smoke-base
  specimens:
    rect: {shape: rectangle, length_mm: 20, width_mm: 10, r_min_mm: 0.3, r_ratio: 1.66, seed: 1}
    disk: {shape: disk, diameter_mm: 10, r_min_mm: 0.3, r_ratio: 1.66, seed: 1}
  material:
    model: parallel_bond
    emod_gpa: 17.5
    kratio: 2.1
    pb_emod_gpa: 10.5
    pb_kratio: 2.1
    pb_tensile_mpa: 85.0
    strength_ratio: 0.8
    friction: 0.5
    pb_friction_angle_deg: 85.0
    pb_radius_multiplier: 1.3
  tests:
    - {test: ucs, specimen: rect, platen_velocity_m_s: 0.1, chunk_steps: 100}
    - {test: brazilian, specimen: disk, platen_velocity_m_s: 0.1, chunk_steps: 100}
  run: {seed: 1}
design:
  kind: full_factorial
  factors:
    pb_tensile_mpa: [45, 85]    # material parameter names: no mapping needed
    emod_gpa: [10, 25]
replicates: 1
responses: [ucs_mpa, tensile_strength_mpa, young_gpa, poisson]
options: {retries: 1, hdf5: false}
