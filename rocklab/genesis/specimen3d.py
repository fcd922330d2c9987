"""3D specimens (issue 31 item 2): the spec, generation and the on-disk cache, as
:mod:`rocklab.genesis.specimen` does them in 2D.

Shapes (the axis is z; sizes in mm):

* ``cylinder``: ``diameter_mm`` and ``length_mm`` (default ``length_mm`` = 2 ``diameter_mm``,
  the L/D of 2 of ISRM's UCS and triaxial specimens); UCS and triaxial;
* ``prism``: ``width_mm`` (x), ``depth_mm`` (y) and ``length_mm`` (z);
* ``disk3d``: ``diameter_mm`` and ``thickness_mm`` (default ``diameter_mm`` / 2, ISRM's
  Brazilian disk); the Brazilian test.

A cylinder and a disk are packed in a faceted cylindrical vessel, a prism in a box
(:mod:`rocklab.genesis.packing3d`). A generated specimen is cached under
``ROCKLAB_CACHE_DIR/specimens3d`` by a key over the spec, :data:`GENESIS3_VERSION` and the code
genesis runs (the 2D :func:`~rocklab.genesis.specimen.genesis_fingerprint` plus the 3D
modules), so what happens to be cached never changes a result.
"""
from __future__ import annotations

import functools
import hashlib
import importlib.util
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import h5py
import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from rocklab.genesis import packing3d as P3
from rocklab.genesis.packing import Genesis
from rocklab.genesis.specimen import (MAX_SIZE_MM, _code_only, cache_dir, cache_key, cached,
                                      genesis_fingerprint, write_specimen_file)

GENESIS3_VERSION = 1
#: the 3D modules genesis runs beyond the 2D fingerprint's
GENESIS3_MODULES = ("rocklab.genesis.packing3d", "rocklab.engine.model3d",
                    "rocklab.engine.state3d", "rocklab.engine.kernel3d_template",
                    "rocklab.contact.linear3d", "rocklab.contact.law3d")


@functools.lru_cache(maxsize=1)
def genesis3_fingerprint() -> str:
    """Hash of the 2D fingerprint and the 3D genesis code (comments and docstrings ignored)."""
    h = hashlib.sha256(genesis_fingerprint().encode())
    for name in GENESIS3_MODULES:
        h.update(name.encode())
        h.update(_code_only(Path(importlib.util.find_spec(name).origin)
                            .read_text(encoding="utf-8")).encode())
    return h.hexdigest()[:16]


class Specimen3Spec(BaseModel):
    """A 3D specimen: shape and sizes [mm], sphere sizes and the genesis fields (the 2D
    :class:`~rocklab.genesis.specimen.SpecimenSpec`'s names and units)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    shape: Literal["cylinder", "prism", "disk3d"]
    diameter_mm: float | None = Field(None, gt=0, le=MAX_SIZE_MM,
                                      description="diameter D of a cylinder or disk3d [mm]")
    length_mm: float | None = Field(None, gt=0, le=MAX_SIZE_MM,
                                    description="length L along the axis of a cylinder or prism "
                                                "[mm] (cylinder default: 2 D)")
    width_mm: float | None = Field(None, gt=0, le=MAX_SIZE_MM,
                                   description="width (x) of a prism [mm]")
    depth_mm: float | None = Field(None, gt=0, le=MAX_SIZE_MM,
                                   description="depth (y) of a prism [mm]")
    thickness_mm: float | None = Field(None, gt=0, le=MAX_SIZE_MM,
                                       description="thickness t of a disk3d [mm] (default D/2)")
    r_min_mm: float = Field(0.3, gt=0, le=MAX_SIZE_MM,
                            description="minimum sphere radius R_min [mm]")
    r_ratio: float = Field(1.66, ge=1.0, le=100.0, description="R_max / R_min [-]")
    density_kg_m3: float = Field(2950.0, gt=0, le=1e5, description="sphere density [kg/m^3]")
    porosity: float = Field(0.38, gt=0, lt=1,
                            description="target porosity [-]: sets how many spheres are drawn "
                                        "(a frictionless sphere packing jams near 0.36-0.38)")
    installation_stress_mpa: float = Field(0.1, gt=0, description="isotropic stress sigma_0 "
                                                                  "[MPa]")
    installation_gap_ratio: float = Field(1e-3, ge=0, description="bond installation gap / "
                                                                  "mean radius [-]")
    packing_emod_gpa: float = Field(20.0, gt=0, description="modulus used while packing [GPa]")
    seed: int = Field(1, ge=0, description="packing seed")

    @model_validator(mode="after")
    def _sizes(self):
        need = {"cylinder": ("diameter_mm",), "disk3d": ("diameter_mm",),
                "prism": ("width_mm", "depth_mm", "length_mm")}[self.shape]
        missing = [k for k in need if getattr(self, k) is None]
        if missing:
            raise ValueError(f"a {self.shape} needs {' and '.join(missing)}")
        foreign = {"cylinder": ("width_mm", "depth_mm", "thickness_mm"),
                   "disk3d": ("width_mm", "depth_mm", "length_mm"),
                   "prism": ("diameter_mm", "thickness_mm")}[self.shape]
        given = [k for k in foreign if getattr(self, k) is not None]
        if given:
            raise ValueError(f"a {self.shape} has no {' or '.join(given)}")
        smallest = min(self.sizes_mm())
        if smallest < 6 * self.r_min_mm * self.r_ratio:
            raise ValueError(
                f"specimen too small: {smallest} mm holds fewer than 3 spheres of R_max "
                f"{self.r_min_mm * self.r_ratio:.3g} mm across")
        return self

    def sizes_mm(self) -> tuple[float, ...]:
        """The specimen's extents [mm]: cylinder (D, L), disk3d (D, t), prism (W, D, L), with
        the defaults applied."""
        if self.shape == "cylinder":
            return (self.diameter_mm, self.length_mm or 2.0 * self.diameter_mm)
        if self.shape == "disk3d":
            return (self.diameter_mm, self.thickness_mm or 0.5 * self.diameter_mm)
        return (self.width_mm, self.depth_mm, self.length_mm)

    def genesis(self, stress_tolerance: float = 0.03, max_servo_steps: int = 60000) -> Genesis:
        """The genesis fields in SI (the 2D :class:`~rocklab.genesis.packing.Genesis`; its
        ``thickness_m`` and ``procedure`` do not apply to spheres)."""
        r_min = self.r_min_mm * 1e-3
        return Genesis(r_min_m=r_min, r_max_m=r_min * self.r_ratio, porosity=self.porosity,
                       density_kg_m3=self.density_kg_m3,
                       installation_stress_pa=self.installation_stress_mpa * 1e6,
                       packing_emod_pa=self.packing_emod_gpa * 1e9, seed=self.seed,
                       thickness_m=1.0, installation_gap_ratio=self.installation_gap_ratio,
                       procedure="servo", stress_tolerance=stress_tolerance,
                       max_servo_steps=max_servo_steps)

    def key(self) -> str:
        """Hash of the spec, :data:`GENESIS3_VERSION` and the genesis code: the cache key."""
        return cache_key(GENESIS3_VERSION, genesis3_fingerprint(), self.model_dump())


@dataclass
class Specimen3:
    """Generated 3D geometry (SI): sphere centres and radii, bondable pairs, extents, info."""

    spec: Specimen3Spec
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    radius: np.ndarray
    bond_pairs: np.ndarray  # (B, 2) int64, i < j
    size_m: tuple  #: cylinder/disk3d (D, L or t); prism (W, D, L) [m], as servoed
    info: dict

    @property
    def n_particles(self) -> int:
        return len(self.x)

    def spheres(self) -> np.ndarray:
        """``(N, 4)`` rows ``x y z r`` [m] (:func:`rocklab.engine.model3d.bonded_assembly`)."""
        return np.column_stack([self.x, self.y, self.z, self.radius])

    def save(self, path: Path) -> None:
        write_specimen_file(path, self.spec, self.info, {"x": self.x, "y": self.y, "z": self.z,
                                                         "radius": self.radius},
                            self.bond_pairs, {"size_m": np.asarray(self.size_m, dtype=float)})

    @classmethod
    def load(cls, path: Path) -> "Specimen3":
        with h5py.File(path, "r") as f:
            return cls(Specimen3Spec.model_validate_json(f.attrs["spec"]), f["x"][()],
                       f["y"][()], f["z"][()], f["radius"][()], f["bond_pairs"][()],
                       tuple(float(v) for v in f.attrs["size_m"]), json.loads(f.attrs["info"]))


def generate_specimen3(spec: Specimen3Spec) -> Specimen3:
    """Run 3D genesis (:mod:`rocklab.genesis.packing3d`) for ``spec``."""
    g = spec.genesis()
    sizes = [v * 1e-3 for v in spec.sizes_mm()]
    if spec.shape == "prism":
        vessel = P3.box_vessel(*sizes)
    else:
        vessel = P3.prism_vessel(0.5 * sizes[0], sizes[1])
    out = P3.pack3d(vessel, g)
    x, y, z, r = out["x"], out["y"], out["z"], out["radius"]
    size_now = out["vessel_size_m"]
    porosity = P3.bulk_porosity3(x, y, z, r, vessel.kind, size_now, 2.0 * g.r_max_m)
    gap = spec.installation_gap_ratio * float(np.mean(r))
    pairs = P3.bondable_pairs3(x, y, z, r, gap)
    coord = np.bincount(pairs[:, 0], minlength=len(x)) + np.bincount(pairs[:, 1], minlength=len(x))
    walls_near = P3.wall_gap_counts(x, y, z, r, vessel.kind, size_now, gap)
    if vessel.kind == "box":
        size_m = size_now
    else:  # the prism's mean apothem is the cylinder's radius
        size_m = (2.0 * size_now[0], size_now[1])
    info = {"porosity": porosity, "wall_stresses_pa": out["wall_stresses_pa"].tolist(),
            "servo_converged": bool(out["servo_converged"]),
            "unbalanced_force_ratio": out["unbalanced_force_ratio"], "steps": int(out["steps"]),
            "n_particles": int(len(x)), "n_bond_pairs": int(len(pairs)),
            "mean_coordination": float(2 * len(pairs) / len(x)),
            # fistPkg's floater criterion (N_f = 3), walls within the gap counted as contacts
            "n_floaters": int(np.count_nonzero(coord + walls_near < 3)),
            "installation_gap_m": gap, "vessel": vessel.kind}
    if "vessel_apothem_range_m" in out:
        info["vessel_apothem_range_m"] = out["vessel_apothem_range_m"]
    return Specimen3(spec, x, y, z, r, pairs, tuple(float(v) for v in size_m), info)


def get_specimen3(spec: Specimen3Spec, use_cache: bool = True) -> Specimen3:
    """The specimen for ``spec``: from the cache if generated before, else generated and
    cached (one process generates, the others wait for its file, as in 2D)."""
    if not use_cache:
        return generate_specimen3(spec)
    return cached(cache_dir() / "specimens3d" / f"{spec.key()}.h5", Specimen3.load,
                  lambda: generate_specimen3(spec))
