"""Specimens: the spec, generation, the on-disk cache and turning one into a bonded model.

A specimen is geometry only (positions, radii, bondable pairs): the same specimen serves every
material of a study, and is generated once per spec and seed and then read from the cache
(``ROCKLAB_CACHE_DIR``, default ``~/.cache/rocklab``).

The cache key covers everything that decides the generated numbers: the spec, the genesis
version, the code genesis runs (:func:`genesis_fingerprint`) and the CPU numba compiles for. A
cache filled by other code or on another kind of CPU is therefore never read back as if this
code had produced it, so a result does not depend on what happened to be cached.
"""
from __future__ import annotations

import ast
import dataclasses
import functools
import hashlib
import importlib.util
import json
import math
import os
import uuid
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import h5py
import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from rocklab.engine.model import Model, validate_material
from rocklab.contact.law import ContactMaterial
from rocklab.engine.state import Particles, RunControl, Walls
from rocklab.genesis.floaters import bondable_pairs
from rocklab.genesis.packing import Genesis, carve_disk, pack_disk, pack_rectangle, relax

GENESIS_VERSION = 3
#: how close the bulk porosity must come to the target (issue 2: "within 0.5 %", read as half a
#: percentage point of a porosity given in per cent, 16 % +- 0.5 %)
POROSITY_TOLERANCE = 0.005


#: SpecimenSpec fields that set how a packing is made rather than its geometry or seed: what a
#: calibration or diagnosis carries from a spec's specimens to every fidelity it runs at
GENESIS_FIELDS = ("genesis", "porosity", "installation_stress_mpa", "installation_gap_ratio",
                  "packing_emod_gpa", "disk_genesis")


#: named genesis presets, written ``genesis: <name>`` in a specimen spec: a procedure and the
#: genesis fields it implies. Fields the spec writes itself win over the preset's; the spec
#: records the preset's name (``genesis_preset``) and holds the resolved fields, so caches,
#: calibrations and provenance see exactly what was packed.
#:
#: ``pfc5``: the specimen genesis that reproduces the paper's PFC2D results (Dang et al. 2021,
#: PFC 5.0) best: the best candidate (``best_candidate``: the most responses within 10 %, then
#: the smallest worst offset) of the comparison on all 38 published PFC2D runs in
#: ``validation/paper/engine_vs_pfc.md`` (section 4b; TS from the paper's 40 mm disk, the rest
#: from the cheap fidelity). The designed search (``genesis_search/report.md``) screened the
#: options; its own choice, g_i 0.1, rested on the 20 mm disk's TS, which reads high. The
#: Brazilian disk is carved from a packed block (``disk_genesis``): over the 38 runs its TS
#: offset is +42 % where the vessel-packed disk's is +124 % (section 4b), the other responses
#: being the rectangles' and unchanged.
GENESIS_PRESETS: dict[str, dict[str, object]] = {
    "pfc5": {"genesis": "servo", "installation_gap_ratio": 0.3, "installation_stress_mpa": 0.1,
             "disk_genesis": "carved"},
}


def genesis_options(spec: "SpecimenSpec", defaults_dropped: bool = True) -> dict:
    """The :data:`GENESIS_FIELDS` of ``spec`` (only those that differ from the defaults when
    ``defaults_dropped``)."""
    out = {}
    for name in GENESIS_FIELDS:
        value = getattr(spec, name)
        if not defaults_dropped or value != SpecimenSpec.model_fields[name].default:
            out[name] = value
    return out


class GenesisWarning(UserWarning):
    """Genesis built the specimen but missed a target of its spec."""

#: modules whose code decides a generated specimen (genesis packs with the engine itself; the
#: contact laws are inlined into the kernel, whose fastmath flags let LLVM reorder across them)
GENESIS_MODULES = ("rocklab.genesis.packing", "rocklab.genesis.specimen", "rocklab.engine.kernel",
                   "rocklab.engine.kernel_template", "rocklab.engine.model",
                   "rocklab.engine.state", "rocklab.contact.law", "rocklab.contact.linear")


def _code_only(source: str) -> str:
    """The syntax tree of ``source`` without comments, docstrings and line numbers."""
    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(body, list) and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant) and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree)


@functools.lru_cache(maxsize=1)
def genesis_fingerprint() -> str:
    """Hash of the code genesis runs (:data:`GENESIS_MODULES`, comments and docstrings ignored),
    the numba version and the CPU numba compiles for (``fastmath`` lets LLVM contract and
    re-associate per CPU, so another CPU may give other bits)."""
    import numba
    from numba.core import config

    h = hashlib.sha256()
    for name in GENESIS_MODULES:
        origin = importlib.util.find_spec(name).origin
        h.update(name.encode())
        h.update(_code_only(Path(origin).read_text(encoding="utf-8")).encode())
    try:
        from llvmlite import binding as llvm

        cpu = config.CPU_NAME or llvm.get_host_cpu_name()
        features = config.CPU_FEATURES or llvm.get_host_cpu_features().flatten()
    except Exception:  # pragma: no cover - llvmlite always has these
        cpu, features = "unknown", ""
    h.update(f"numba {numba.__version__} cpu {cpu} {features}".encode())
    return h.hexdigest()[:16]


MAX_SIZE_MM = 1e4
"""Largest specimen dimension a spec may give [mm] (10 m)."""


class SpecimenSpec(BaseModel):
    """A specimen as the paper's Table 3 describes it (sizes in mm)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    # upper bounds: far beyond any lab specimen or mineral (a larger value is a typo, and the
    # engine's SI arithmetic must not overflow on it)
    shape: Literal["rectangle", "disk"] = "rectangle"
    length_mm: float | None = Field(None, gt=0, le=MAX_SIZE_MM,
                                    description="height L of a rectangle [mm]")
    width_mm: float | None = Field(None, gt=0, le=MAX_SIZE_MM,
                                   description="width W of a rectangle [mm]")
    diameter_mm: float | None = Field(None, gt=0, le=MAX_SIZE_MM,
                                      description="diameter D of a disk [mm]")
    r_min_mm: float = Field(0.3, gt=0, le=MAX_SIZE_MM,
                            description="minimum particle radius R_min [mm]")
    r_ratio: float = Field(1.66, ge=1.0, le=100.0, description="R_max / R_min [-]")
    density_kg_m3: float = Field(2950.0, gt=0, le=1e5, description="particle density [kg/m^3]")
    porosity: float = Field(0.16, gt=0, lt=1, description="target porosity of the packing [-]")
    genesis: Literal["servo", "distribute", "distribute_servo", "pfc5"] = Field(
        "servo", description="packing procedure: 'servo' (radius expansion, then the vessel "
                             "servoed to installation_stress_mpa; P&C 2004, fistPkg), "
                             "'distribute' (PFC 5 ball distribute at the porosity, overlaps "
                             "allowed, relaxed in the fixed vessel: no servo), "
                             "'distribute_servo' (the same, then the vessel servoed to "
                             "installation_stress_mpa: PFC 5 practice), or a preset "
                             "(GENESIS_PRESETS: 'pfc5', the genesis that reproduces the paper's "
                             "PFC2D runs best), resolved to its procedure and fields")
    disk_genesis: Literal["vessel", "carved"] = Field(
        "vessel", description="how a disk specimen is made: 'vessel' (packed in a polygonal "
                              "vessel of the disk's size, so the rim is a packed wall surface) "
                              "or 'carved' (a square block of the same genesis packed, the "
                              "disks whose centres lie inside the circle kept, then bonded: a "
                              "rim cut through the packing); no effect on a rectangle")
    genesis_preset: Literal["pfc5"] | None = Field(
        None, description="the preset the genesis fields came from (set when genesis names one)")
    installation_stress_mpa: float = Field(0.1, gt=0, description="isotropic stress sigma_0 [MPa]")
    installation_gap_ratio: float = Field(
        1e-3, ge=0, description="bond installation gap / mean radius [-]")
    packing_emod_gpa: float = Field(20.0, gt=0, description="modulus used while packing [GPa]")
    thickness_m: float = Field(1.0, gt=0, description="disk thickness t [m] (PFC2D: 1)")
    seed: int = Field(1, ge=0, description="packing seed")

    @model_validator(mode="before")
    @classmethod
    def _resolve_preset(cls, data):
        """``genesis: <preset>`` -> the preset's procedure and fields, under the spec's own."""
        if isinstance(data, dict) and data.get("genesis") in GENESIS_PRESETS:
            name = data["genesis"]
            data = {**GENESIS_PRESETS[name], **{k: v for k, v in data.items() if k != "genesis"},
                    "genesis_preset": name}
            data["genesis"] = GENESIS_PRESETS[name]["genesis"]
        return data

    @model_validator(mode="after")
    def _sizes(self):
        if self.shape == "rectangle" and (self.length_mm is None or self.width_mm is None):
            raise ValueError("a rectangle needs length_mm and width_mm")
        if self.shape == "disk" and self.diameter_mm is None:
            raise ValueError("a disk needs diameter_mm")
        smallest = min(v for v in (self.length_mm, self.width_mm, self.diameter_mm) if v)
        if smallest < 6 * self.r_min_mm * self.r_ratio:
            raise ValueError(
                f"specimen too small: {smallest} mm holds fewer than 3 particles of R_max "
                f"{self.r_min_mm * self.r_ratio:.3g} mm across")
        return self

    def key(self) -> str:
        """Hash of the spec, the genesis version and :func:`genesis_fingerprint`: the cache key."""
        # the preset's name decides nothing the resolved fields do not: not part of the key
        # ... nor does disk_genesis of a rectangle
        exclude = {"genesis_preset"} | ({"disk_genesis"} if self.shape == "rectangle" else set())
        return cache_key(GENESIS_VERSION, genesis_fingerprint(), self.model_dump(exclude=exclude))


def cache_key(version: int, fingerprint: str, fields: dict) -> str:
    """The cache key of a specimen (2D and 3D): the first 16 hex digits of the SHA-256 of the
    canonical JSON of the genesis version, the code fingerprint and the spec's fields."""
    blob = json.dumps({"v": version, "code": fingerprint, **fields}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


@dataclass
class Specimen:
    """Generated geometry (SI): positions, radii, bondable pairs and genesis diagnostics."""

    spec: SpecimenSpec
    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    bond_pairs: np.ndarray  # (B, 2) int64, i < j
    width_m: float
    height_m: float
    info: dict

    @property
    def n_particles(self) -> int:
        return len(self.x)

    def save(self, path: Path) -> None:
        write_specimen_file(path, self.spec, self.info, {"x": self.x, "y": self.y,
                                                         "radius": self.radius},
                            self.bond_pairs, {"width_m": self.width_m, "height_m": self.height_m})

    @classmethod
    def load(cls, path: Path) -> "Specimen":
        with h5py.File(path, "r") as f:
            spec = SpecimenSpec.model_validate_json(f.attrs["spec"])
            return cls(spec, f["x"][()], f["y"][()], f["radius"][()], f["bond_pairs"][()],
                       float(f.attrs["width_m"]), float(f.attrs["height_m"]),
                       json.loads(f.attrs["info"]))


def write_specimen_file(path: Path, spec, info: dict, arrays_m: dict, bond_pairs: np.ndarray,
                        attrs: dict) -> None:
    """A specimen's HDF5 file (2D and 3D): the spec (JSON) and its cache key, the info,
    ``attrs``, each array of ``arrays_m`` [m] and the bondable pairs; written to a unique
    temporary name first (several workers may pack the same specimen at once), then moved."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    with h5py.File(tmp, "w") as f:
        f.attrs["spec"] = spec.model_dump_json()
        f.attrs["key"] = spec.key()
        f.attrs["info"] = json.dumps(info)
        for name, value in attrs.items():
            f.attrs[name] = value
        for name, data in arrays_m.items():
            d = f.create_dataset(name, data=data)
            d.attrs["unit"] = "m"
        f.create_dataset("bond_pairs", data=bond_pairs)
    os.replace(tmp, path)


def cache_dir() -> Path:
    return Path(os.environ.get("ROCKLAB_CACHE_DIR", Path.home() / ".cache" / "rocklab"))


def get_specimen(spec: SpecimenSpec, use_cache: bool = True) -> Specimen:
    """The specimen for ``spec``: from the cache if generated before, else generated and cached."""
    if not use_cache:
        return generate_specimen(spec)
    return cached(cache_dir() / "specimens" / f"{spec.key()}.h5", Specimen.load,
                  lambda: generate_specimen(spec))


def cached(path: Path, load, generate):
    """``load(path)`` if the file is there and whole, else ``generate()``, saved there (its
    ``save(path)``) and returned: one process generates, the others wait for its file, so genesis
    runs once per specimen (the 2D and the 3D caches)."""
    if path.exists():  # the usual case, without the lock (files appear whole: os.replace)
        try:
            return load(path)
        except (OSError, KeyError, ValueError):
            pass  # a torn file from a killed run of older code: regenerate under the lock
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_name(path.name + ".lock"), "a") as lock:
        _lock_exclusive(lock)
        if path.exists():
            try:
                return load(path)
            except (OSError, KeyError, ValueError):
                path.unlink(missing_ok=True)  # a torn file from a killed run: regenerate
        specimen = generate()
        specimen.save(path)  # atomic: a unique temporary file, then os.replace
        return specimen


def _lock_exclusive(f) -> None:
    """Block until this process holds an exclusive lock on ``f`` (released when it closes)."""
    try:
        import fcntl
    except ImportError:  # not POSIX: the atomic save still keeps the cache whole
        return
    fcntl.flock(f.fileno(), fcntl.LOCK_EX)


def generate_specimen(spec: SpecimenSpec) -> Specimen:
    """Run material genesis (see :mod:`rocklab.genesis.packing`) for ``spec``."""
    r_max = Genesis.of(spec).r_max_m
    if spec.shape == "rectangle":
        out = pack_rectangle(spec)
        w, h = out["vessel_width_m"], out["vessel_height_m"]
        # the window of the bulk porosity (2 R_max inside the walls)
        window_area = (w - 4 * r_max) * (h - 4 * r_max)
    else:
        out = carve_disk(spec) if spec.disk_genesis == "carved" else pack_disk(spec)
        w = h = out["vessel_diameter_m"]
        window_area = math.pi * (0.5 * w - 2 * r_max) ** 2
    x, y, r = out["x"], out["y"], out["radius"]
    info = {k: (v.tolist() if isinstance(v, np.ndarray) and v.size <= 8 else v)
            for k, v in out.items() if k not in ("x", "y", "radius")}
    info = {k: (float(v) if isinstance(v, (np.floating,)) else v) for k, v in info.items()}
    # the target porosity only sets how many disks are drawn: a frictionless packing servoed to
    # sigma_0 jams at its own density (bulk 0.1585-0.1606 for the default size distribution on
    # 40 x 20 mm, seeds 1-6), so a target far from it is not reached and the user is told (a
    # much looser target leaves the walls to compact an unjammed assembly, which jams somewhat
    # looser: 0.24 gives 0.189 on 20 x 10 mm, seed 1). A
    # small window scatters from seed to seed by about 0.05 / sqrt(N) for N disks in it
    # (measured: 0.0038 at N ~ 260 on 20 x 10 mm, 0.0009 at N ~ 1,200 on 40 x 20 mm), so the
    # warning allows three such deviations on top of the tolerance; porosity_target_met does not
    n_window = max(1.0, (1.0 - info["porosity"]) * window_area / (math.pi * float(np.mean(r**2))))
    scatter = 0.05 / math.sqrt(n_window)
    miss = abs(info["porosity"] - spec.porosity)
    info["porosity_sampling_scatter"] = scatter
    info["porosity_target_met"] = bool(miss <= POROSITY_TOLERANCE)
    if spec.genesis == "servo" and miss > POROSITY_TOLERANCE + 3 * scatter:
        warnings.warn(
            f"genesis: specimen field 'porosity' = {spec.porosity}: the frictionless packing at "
            f"installation_stress_mpa = {spec.installation_stress_mpa} jams at a bulk porosity "
            f"of {info['porosity']:.4f}, more than {POROSITY_TOLERANCE} (+ 3 x {scatter:.4f} "
            f"sampling scatter) from the target", GenesisWarning, stacklevel=2)
    gap = spec.installation_gap_ratio * float(np.mean(r))
    pairs = bondable_pairs(x, y, r, gap)
    coord = np.bincount(pairs[:, 0], minlength=len(x)) + np.bincount(pairs[:, 1], minlength=len(x))
    # n_floaters is PFC's criterion (N_f = 3 contacts) counted in the vessel, walls included
    # (genesis leaves none); particles on the walls may have two bonds once the vessel is gone
    info.update(n_particles=int(len(x)), n_bond_pairs=int(len(pairs)),
                n_surface_below_three_bonds=int(np.count_nonzero(coord < 3)),
                mean_coordination=float(2 * len(pairs) / len(x)), installation_gap_m=gap)
    return Specimen(spec, x, y, r, pairs, float(w), float(h), info)


def build_model(specimen: Specimen, material: ContactMaterial, control: RunControl | None = None,
                seed: int = 0, relax_steps: int = 20000) -> Model:
    """A bonded model of ``specimen`` with ``material``: bonds installed, vessel removed, relaxed.

    Bonds start stress-free at the genesis geometry; relaxing without the vessel lets the bonds
    take up the locked-in forces of the linear contacts (P&C 2004 §3.1 step 5). Per-bond strengths
    are drawn from ``seed``.
    """
    validate_material(material)
    control = control or RunControl()
    s = specimen.spec
    # the bondable pairs reach the installation gap: the neighbour skin must too (PFC bonds
    # only existing contacts, so its contact detection covers g_i the same way)
    gap_m = s.installation_gap_ratio * float(np.mean(specimen.radius))
    skin_m = control.skin_m if control.skin_m > 0 else 0.2 * float(specimen.radius.min())
    if skin_m < 1.1 * gap_m:
        control = dataclasses.replace(control, skin_m=1.1 * gap_m)
    particles = Particles.create(specimen.x, specimen.y, specimen.radius, s.density_kg_m3,
                                 s.thickness_m)
    model = Model(particles, Walls.empty(), material, control, s.thickness_m)
    # the contact model takes the packing over: bonds (or flat joints) at the bondable pairs,
    # its own microstructure, and the locked-in forces of the installation stress
    material.plugin.install(model, specimen.bond_pairs, np.random.default_rng(seed),
                            s.packing_emod_gpa * 1e9)
    if relax_steps > 0:
        relax(model, relax_steps, ratio=1e-3)
    return model
