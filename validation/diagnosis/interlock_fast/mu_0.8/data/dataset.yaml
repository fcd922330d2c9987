# rocklab measured data set; format: rocklab/data/dataset_format.md
name: engine-rolling-friction-0p8
rock: synthetic
source: "rocklab engine, fast fidelity, seeds [101, 102, 103, 104, 105], extensions {'rolling_friction': 0.8}"
properties:
  ucs_mpa: 102.28008385533967
  tensile_strength_mpa: 18.894239604125566
  young_gpa: 18.820085194143406
specimens:
- id: U101
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U101.csv
  peak_stress_mpa: 102.8147958677722
- id: B101
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 22.049731392918876
- id: T8s101
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 130.99747545902315
- id: T16s101
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 159.4903120624777
- id: T32s101
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 222.79583379935926
- id: T48s101
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 299.5188636880586
- id: U102
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U102.csv
  peak_stress_mpa: 94.16866061665549
- id: B102
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 16.42414638029301
- id: T8s102
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 121.78665259793112
- id: T16s102
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 142.87203810227257
- id: T32s102
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 200.98939626599326
- id: T48s102
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 259.4264631898273
- id: U103
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U103.csv
  peak_stress_mpa: 106.13314388660604
- id: B103
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 17.8535050092697
- id: T8s103
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 128.17346879966695
- id: T16s103
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 154.59114688867498
- id: T32s103
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 223.9569028114416
- id: T48s103
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 287.20124470813545
- id: U104
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U104.csv
  peak_stress_mpa: 113.23070693188609
- id: B104
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 19.65329835959804
- id: T8s104
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 138.94231190494284
- id: T16s104
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 166.4590807779671
- id: T32s104
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 219.3553218118414
- id: T48s104
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 285.3752024240863
- id: U105
  test: ucs
  length_mm: 32.0
  width_mm: 16.0
  curve: ucs_U105.csv
  peak_stress_mpa: 95.05311197377856
- id: B105
  test: brazilian
  diameter_mm: 20.0
  tensile_strength_mpa: 18.490516878548224
- id: T8s105
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 8.0
  peak_stress_mpa: 129.34290126782366
- id: T16s105
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 16.0
  peak_stress_mpa: 161.43507073485222
- id: T32s105
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 32.0
  peak_stress_mpa: 212.1814152376477
- id: T48s105
  test: triaxial
  length_mm: 32.0
  width_mm: 16.0
  confining_mpa: 48.0
  peak_stress_mpa: 263.02924720455906
