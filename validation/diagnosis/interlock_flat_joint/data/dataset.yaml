# rocklab measured data set; format: rocklab/data/dataset_format.md
name: engine-flat-joint-barun
rock: synthetic
source: "rocklab engine, fast fidelity, seeds [101, 102, 103, 104, 105], model flat_joint, genesis {'installation_gap_ratio': 0.5}, extensions {}"
properties:
  ucs_mpa: 164.1040524681643
  tensile_strength_mpa: 9.362242482478106
  young_gpa: 23.562176508094787
specimens:
- id: U101
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U101.csv
  peak_stress_mpa: 182.6127747998356
- id: B101
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 9.509427110275336
- id: T8s101
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 266.5078965289283
- id: T16s101
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 387.12444500836585
- id: T32s101
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 587.4641814893475
- id: T48s101
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 773.529775261557
- id: U102
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U102.csv
  peak_stress_mpa: 149.69056197600491
- id: B102
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 9.782884004719472
- id: T8s102
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 240.44945104545
- id: T16s102
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 389.1789388645745
- id: T32s102
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 597.0834845546883
- id: T48s102
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 770.9169527439469
- id: U103
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U103.csv
  peak_stress_mpa: 172.53244287589996
- id: B103
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 7.909869909867174
- id: T8s103
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 264.5403906715348
- id: T16s103
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 376.6542024489322
- id: T32s103
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 613.5030517876155
- id: T48s103
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 769.683658036645
- id: U104
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U104.csv
  peak_stress_mpa: 174.09695670249445
- id: B104
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 8.121975799362685
- id: T8s104
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 287.4964804221703
- id: T16s104
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 420.13668030170476
- id: T32s104
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 629.646299223329
- id: T48s104
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 800.3227216685059
- id: U105
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U105.csv
  peak_stress_mpa: 141.58752598658654
- id: B105
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 11.487055588165857
- id: T8s105
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 257.04598041804803
- id: T16s105
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 372.3917578914005
- id: T32s105
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 540.6901078732176
- id: T48s105
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 693.4886670672444
