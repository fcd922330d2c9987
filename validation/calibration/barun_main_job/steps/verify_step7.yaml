schema_version: 1
name: barun-dolomite
description: "rocklab-calibrated flat joint; UCS, Brazilian, triaxial 5/10/20 MPa on the paper's geometry"
specimens:
  rect:                       # Dang et al. 2021 Table 3: UCS and triaxial specimens
    shape: rectangle
    length_mm: 80
    width_mm: 40
    r_min_mm: 0.3
    r_ratio: 1.66
    density_kg_m3: 2950
    seed: 1
    installation_gap_ratio: 0.5   # flat joints at every pair with a gap <= 0.5 mean radii
  disk:                       # Table 3: Brazilian specimen
    shape: disk
    diameter_mm: 40
    r_min_mm: 0.3
    r_ratio: 1.66
    density_kg_m3: 2950
    seed: 1
    installation_gap_ratio: 0.5
material:
  model: flat_joint
  emod_gpa: 22.35             # E* [GPa]
  kratio: 2.09                # kappa* = k_n/k_s
  fj_tensile_mpa: 12.8        # sigma_c of an element
  fj_cohesion_mpa: 69.0       # c of an element
  friction: 1.01              # mu (residual friction of a broken element)
  fj_friction_angle_deg: 30.0 # phi of a bonded element
  fj_radius_multiplier: 1.0   # lambda (interface half-length R = lambda min(R1, R2))
  fj_elements: 2              # N_r
  slit_fraction: 0.0
tests:
  - {test: ucs, specimen: rect}
  - {test: brazilian, specimen: disk}
  - {test: triaxial, specimen: rect, confining_mpa: [5, 10, 20]}
run:
  damping: 0.7
  seed: 1
  packing_seeds: [2, 3]
measured:
  dataset: ../../../../rocklab/data/datasets/barun_dolomite
