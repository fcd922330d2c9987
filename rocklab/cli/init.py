"""``rocklab init DIR``: a data-set template and a run spec for the user's own rock.

Writes ``DIR/dataset.yaml`` (a commented manifest in the format of
``rocklab/data/dataset_format.md``: summary values, specimens with their sizes, a curve),
``DIR/ucs_U1.csv`` (the curve's columns) and ``DIR/spec.yaml`` (a run spec whose
``measured.dataset`` is DIR). Every value to measure is the placeholder
:data:`rocklab.data.dataset.PLACEHOLDER`; loading the data set names each one still left.
Nothing is overwritten without ``--force`` (exit 2).
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import Optional

import typer

from rocklab.cli.common import bad_input, check_output_dir, out

PLACEHOLDER = "FILL_ME"  # rocklab.data.dataset.PLACEHOLDER (not imported: --help stays light)

DATASET_TEMPLATE = """\
# A measured data set for rocklab (format: rocklab/data/dataset_format.md in the package).
# This manifest and the curve files beside it are the input of `rocklab calibrate` and
# `rocklab diagnose`. Put your measured value in place of every FILL_ME, and delete the lines
# (or whole specimens) you did not measure: every part but name, rock and source is optional.
# Units are fixed and written into the names. Stress and axial strain are positive in
# compression; lateral strain is negative when the specimen expands.
# `rocklab run {folder}/spec.yaml --out RUN` reads this file first and names any problem.
name: {name}                      # short id, [a-z0-9-]
rock: FILL_ME                     # the rock, e.g. dolomite
source: FILL_ME                   # where the values come from (lab, report, paper)
density_kg_m3: FILL_ME            # bulk density [kg/m^3] (optional)
properties:                       # summary values, any subset of these keys
  ucs_mpa: FILL_ME                # uniaxial compressive strength UCS [MPa]
  tensile_strength_mpa: FILL_ME   # tensile strength TS (Brazilian) [MPa]
  young_gpa: FILL_ME              # Young's modulus E [GPa]
  poisson: FILL_ME                # Poisson's ratio nu [-]
  friction_angle_deg: FILL_ME     # Mohr-Coulomb friction angle theta [deg]
  cohesion_mpa: FILL_ME           # Mohr-Coulomb cohesion C [MPa]
specimens:                        # individual tests, any number: copy a block per specimen;
                                  # replicates (same test and confinement) are kept apart
  - id: U1
    test: ucs                     # ucs | brazilian | triaxial (a plugin may add more)
    length_mm: FILL_ME            # specimen size [mm], where known
    width_mm: FILL_ME
    curve: ucs_U1.csv             # columns: axial_strain, axial_stress_mpa[, lateral_strain]
    peak_stress_mpa: FILL_ME      # [MPa]; optional when a curve is given (its largest stress)
  - id: T10a
    test: triaxial
    confining_mpa: FILL_ME        # confining pressure sigma3 [MPa]
    peak_stress_mpa: FILL_ME      # peak axial stress sigma1 [MPa] (not the deviator)
    # curve: tri_T10a.csv         # optional, same columns as ucs
  - id: B1
    test: brazilian
    diameter_mm: FILL_ME          # [mm]
    thickness_mm: FILL_ME         # [mm]
    peak_load_kn: FILL_ME         # failure load [kN]; or tensile_strength_mpa: directly
"""

CURVE_TEMPLATE = """\
axial_strain,axial_stress_mpa,lateral_strain
FILL_ME,FILL_ME,FILL_ME
"""

SPEC_TEMPLATE = """\
# A run spec for {name} (`rocklab run {folder}/spec.yaml --out RUN`; a spec's format:
# `rocklab schema`). The specimens are Dang et al. (2021)'s geometry (Table 3): on two cores the
# three tests take some 10-30 minutes. The material is a start only (the paper's calibrated
# Barun dolomite, Table 6 step 6): `rocklab calibrate {folder} --out {folder}/calibrated`
# finds micro-parameters for your rock and writes them to {folder}/calibrated/material.yaml;
# copy its material: here. Give the triaxial test your data set's confining pressures.
schema_version: 1
name: {name}
specimens:
  rect: {{shape: rectangle, length_mm: 80, width_mm: 40, r_min_mm: 0.3, r_ratio: 1.66, seed: 1}}
  disk: {{shape: disk, diameter_mm: 40, r_min_mm: 0.3, r_ratio: 1.66, seed: 1}}
material:
  model: parallel_bond          # `rocklab plugins` lists the contact models
  emod_gpa: 17.5                # particle effective modulus E_c [GPa]
  kratio: 2.1                   # k_n/k_s [-]
  pb_emod_gpa: 10.5             # bond effective modulus E_bar [GPa]
  pb_kratio: 2.1                # kn_bar/ks_bar [-]
  pb_tensile_mpa: 85.0          # bond tensile strength sigma_c_bar [MPa]
  strength_ratio: 0.8           # K_sigma = c_bar/sigma_c_bar [-]
  friction: 0.5                 # particle friction mu [-]
  pb_friction_angle_deg: 85.0   # bond friction angle phi_bar [deg]
  pb_radius_multiplier: 1.3     # bond radius multiplier lambda [-]
tests:
  - {{test: ucs, specimen: rect}}
  - {{test: brazilian, specimen: disk}}
  - {{test: triaxial, specimen: rect, confining_mpa: [5, 10, 20]}}
run: {{seed: 1}}
measured: {{dataset: .}}          # this folder's dataset.yaml: prints measured vs simulated
"""

FILES = ("dataset.yaml", "ucs_U1.csv", "spec.yaml")
"""What ``rocklab init`` writes into DIR."""


def default_name(folder: Path) -> str:
    """A data-set and spec name (``[a-z0-9-]+``) from the folder's name; ``my-rock`` if none."""
    slug = re.sub(r"[^a-z0-9-]+", "-", folder.resolve().name.lower()).strip("-")
    return slug or "my-rock"


def write_templates(folder: Path, name: str) -> list[Path]:
    """Write the templates into ``folder`` (made if needed); returns the files written."""
    folder.mkdir(parents=True, exist_ok=True)
    texts = {"dataset.yaml": DATASET_TEMPLATE.format(name=name, folder=folder),
             "ucs_U1.csv": CURVE_TEMPLATE,
             "spec.yaml": SPEC_TEMPLATE.format(name=name, folder=folder)}
    written = []
    for fname in FILES:
        path = folder / fname
        path.write_text(texts[fname], encoding="utf-8")
        written.append(path)
    return written


def init(
    folder: Path = typer.Argument(..., metavar="DIR",
                                  help="folder for the templates (made if it does not exist)"),
    name: Optional[str] = typer.Option(
        None, "--name", help="name of the data set and the spec, [a-z0-9-]+ (default: from "
                             "DIR's name)"),
    force: bool = typer.Option(False, "--force", help="overwrite the templates in DIR"),
):
    """Start from your own measurements: write a data-set template and a run spec into DIR.

    DIR/dataset.yaml (summary values, specimens and sizes, a curve), DIR/ucs_U1.csv (the
    curve's columns) and DIR/spec.yaml (a run spec measured against DIR).

    Replace every FILL_ME with your value (or delete the line), then `rocklab calibrate DIR`,
    `rocklab run DIR/spec.yaml --out RUN` and `rocklab diagnose DIR`.
    """
    if name is None:
        name = default_name(folder)
    elif not re.fullmatch(r"[a-z0-9-]+", name):
        bad_input("must be lower-case letters, digits and '-'", field="--name", value=name)
    existing = [folder / f for f in FILES if (folder / f).exists()]
    if existing and not force:
        bad_input(f"{', '.join(map(str, existing))} {'exists' if len(existing) == 1 else 'exist'}"
                  "; use --force to overwrite")
    check_output_dir(folder, "DIR")
    written = write_templates(folder, name)
    out.print(f"wrote {', '.join(str(p) for p in written)}", highlight=False)
    out.print(f"next: put your values in place of every {PLACEHOLDER} in {folder}/dataset.yaml "
              f"and {folder}/ucs_U1.csv (or delete what you did not measure), then "
              f"`rocklab calibrate {folder} --out {folder}/calibrated`", highlight=False)
