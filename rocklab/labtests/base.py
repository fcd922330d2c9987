"""The lab-test plugin interface, the shared loading driver and the result type.

A lab test is a class with a ``name``, a frozen pydantic ``Params`` model (``extra="forbid"``),
the ``outputs`` it promises in its summary, the specimen ``shape`` it needs, and one method
``run(ctx, params) -> TestResult``. The :class:`TestContext` hands it everything it may touch:
the specimen factory, the material, run controls, the seed and a progress reporter. Tests drive
walls and read observables through :class:`rocklab.engine.model.Model`; none touches files.

Every test returns the same :class:`TestResult` (curves, summary values with units in their
names, crack log, frames, quasi-static checks), so results files, analyses and studies never
special-case a test.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, ClassVar, Literal, Protocol

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from rocklab.engine.model import Model
from rocklab.engine.state import RunControl, Walls
from rocklab.genesis.specimen import Specimen, SpecimenSpec, build_model, get_specimen


class LabTestParams(BaseModel):
    """Parameters every loading test shares (validated once, at spec load)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    specimen: str = Field(description="name of a specimen in the spec's `specimens` section")
    platen_velocity_m_s: float = Field(
        0.05, gt=0, le=5.0,
        description="closing speed of the platens (each moves at half of it) [m/s]")
    ramp_steps: int = Field(2000, ge=0, description="steps over which the platen speed ramps up")
    stop_post_peak_fraction: float = Field(
        0.7, gt=0, lt=1, description="stop once the load falls below this fraction of the peak")
    max_axial_strain: float = Field(0.05, gt=0, lt=0.5, description="hard stop strain [-]")
    post_peak_strain_factor: float = Field(
        2.0, gt=1.0,
        description="also stop once the strain reaches this multiple of the peak strain with "
                    "the load below the peak (confined specimens soften too little to reach the "
                    "fraction rule)")
    loading: Literal["adaptive", "constant"] = Field(
        "constant",
        description="platen-velocity schedule: 'constant' closes at platen_velocity_m_s "
                    "throughout; 'adaptive' closes elastic_velocity_factor times faster until "
                    "the first bond breaks, then eases to platen_velocity_m_s over "
                    "transition_steps and keeps it through the peak and the post-peak drop")
    elastic_velocity_factor: float = Field(
        2.0, ge=1.0, le=4.0,
        description="adaptive loading: platen speed before the first crack, in multiples of "
                    "platen_velocity_m_s [-]")
    transition_steps: int = Field(
        2000, ge=0, le=100000,
        description="adaptive loading: steps over which the speed eases from the elastic "
                    "stage's to platen_velocity_m_s once the first bond has broken")
    chunk_steps: int = Field(250, ge=10, le=100000, description="steps between measurements")
    frames: int = Field(4, ge=0, le=50,
                        description="particle-state frames kept in the result, at regular "
                                    "axial-strain intervals from the start to the end (with 3 "
                                    "or more, one more at the peak stress)")


@dataclass
class Frame:
    """A snapshot of particle and bond states (SI)."""

    label: str
    step: int
    axial_strain: float
    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    omega: np.ndarray
    bond_i: np.ndarray
    bond_j: np.ndarray
    bond_state: np.ndarray
    bond_normal_force_n: np.ndarray

    @classmethod
    def capture(cls, model: Model, label: str, axial_strain: float) -> "Frame":
        p = model.particles
        c = model.contacts
        n = c.count
        state, normal_force = model.bond_summary()
        ever = state > 0
        return cls(label, model.step, float(axial_strain), p.x.copy(), p.y.copy(),
                   p.radius.copy(), p.vx.copy(), p.vy.copy(), p.omega.copy(),
                   c.i[:n][ever].copy(), c.j[:n][ever].copy(), state[ever].astype(np.int8),
                   normal_force[ever])


@dataclass
class TestResult:
    """What every lab test returns.

    Attributes
    ----------
    test : str
        Plugin name.
    params : dict
        The resolved test parameters.
    curves : dict[str, np.ndarray]
        Sampled histories, one value per measurement (unit in the key:
        ``axial_strain``, ``axial_stress_mpa``, ``lateral_strain``, ``n_cracks_tensile`` ...).
        Multi-stage tests prefix keys with the stage (``c5_axial_stress_mpa``).
    summary : dict[str, float]
        Macro-properties with units in their keys (``ucs_mpa``, ``young_gpa``, ...).
    cracks : dict[str, np.ndarray]
        The crack log (see :class:`rocklab.engine.state.CrackLog`).
    checks : dict[str, float]
        Quasi-static checks (force balance, kinetic/strain energy, ...).
    warnings : list[str]
    frames : list[Frame]
    """

    __test__ = False  # not a pytest class

    test: str
    params: dict
    curves: dict[str, np.ndarray] = field(default_factory=dict)
    summary: dict[str, float] = field(default_factory=dict)
    cracks: dict[str, np.ndarray] = field(default_factory=dict)
    checks: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    frames: list[Frame] = field(default_factory=list)
    specimen_info: dict = field(default_factory=dict)
    wall_s: float = 0.0
    steps: int = 0


class Progress(Protocol):
    def update(self, test: str, axial_strain: float, stress_mpa: float) -> None: ...


class _NoProgress:
    def update(self, test: str, axial_strain: float, stress_mpa: float) -> None:
        pass


def load_specimen(spec):
    """The specimen of a 2D or a 3D spec, generated or read from its cache
    (:func:`rocklab.genesis.specimen.get_specimen`, :func:`rocklab.genesis.specimen3d.
    get_specimen3`)."""
    from rocklab.genesis.specimen3d import Specimen3Spec, get_specimen3

    return get_specimen3(spec) if isinstance(spec, Specimen3Spec) else get_specimen(spec)


@dataclass
class TestContext:
    """What a lab test may use: specimens, material, controls, seed and progress display."""

    __test__ = False  # not a pytest class

    specimens: dict[str, SpecimenSpec]
    material: Any  # rocklab.contact.law.ContactMaterial
    control: RunControl = field(default_factory=RunControl)
    seed: int = 0
    progress: Progress = field(default_factory=_NoProgress)
    specimen_loader: Callable[[SpecimenSpec], Specimen] = load_specimen
    #: the material's 3D form, for a spec with 3D specimens (rocklab.labtests.form3d)
    material3d: Any = None

    def specimen(self, name: str) -> Specimen:
        if name not in self.specimens:
            raise KeyError(f"unknown specimen {name!r}; defined: {', '.join(self.specimens)}")
        return self.specimen_loader(self.specimens[name])

    def model(self, name: str) -> tuple[Model, Specimen]:
        specimen = self.specimen(name)
        return build_model(specimen, self.material, RunControl(**vars(self.control)),
                           seed=self.seed), specimen


class LabTest(Protocol):
    """What the runner needs of a lab test plugin.

    ``produces`` (optional, default none) declares the macro-properties the test gives: a
    property name (the data-set format's keys, ``ucs_mpa``, ..., or a name of the plugin's own
    such as ``direct_tensile_strength_mpa``) -> the key of the test's summary that holds it. A
    test with ``envelope_points = True`` (optional) also leaves the peak envelope in its curves
    (``envelope_sigma3_mpa``, ``envelope_sigma1_mpa`` [MPa]), from which the runner fits the
    rock's theta and C with the UCS (:func:`rocklab.runner.properties_of`). Calibration,
    diagnosis and studies find a property's test through these declarations alone, so a
    third-party test's property is a calibration target like a built-in one.
    """

    name: ClassVar[str]
    Params: ClassVar[type[BaseModel]]
    outputs: ClassVar[tuple[str, ...]]
    shape: ClassVar[str]

    def run(self, ctx: TestContext, params: BaseModel) -> TestResult: ...


# ---------------------------------------------------------------------------------------------
# shared machinery for tests loaded between two platens


def between_platens(ctx: TestContext, specimen: str) -> tuple[Model, Specimen]:
    """The bonded model of the specimen named ``specimen`` (:meth:`TestContext.model`) with a
    bottom and a top platen touching it (:func:`add_platens`), and the specimen."""
    model, spec = ctx.model(specimen)
    add_platens(model, spec.width_m)
    return model, spec


def add_platens(model: Model, specimen_width_m: float, extra_walls: Walls | None = None) -> None:
    """Put a bottom and a top platen (frictionless walls) touching the specimen.

    Walls 0 and 1 are the bottom and top platens; ``extra_walls`` are appended after them.
    """
    p = model.particles
    ybot = float(np.min(p.y - p.radius))
    ytop = float(np.max(p.y + p.radius))
    xmin = float(np.min(p.x - p.radius))
    xmax = float(np.max(p.x + p.radius))
    ext = 1.0 * specimen_width_m
    p0 = [(xmin - ext, ybot), (xmax + ext, ytop)]
    p1 = [(xmax + ext, ybot), (xmin - ext, ytop)]
    normals = [(0.0, 1.0), (0.0, -1.0)]
    if extra_walls is not None:
        for k in range(len(extra_walls)):
            p0.append((extra_walls.x0[k], extra_walls.y0[k]))
            p1.append((extra_walls.x1[k], extra_walls.y1[k]))
            normals.append((extra_walls.nx[k], extra_walls.ny[k]))
    model.walls = Walls.create(p0, p1, normals)
    model.__post_init__()  # new walls: fresh wall arrays and a rebuild


def platen_gap_m(model: Model) -> float:
    return float(model.walls.y0[1] - model.walls.y0[0])


def platen_forces_n(model: Model) -> tuple[float, float]:
    return model.walls.normal_force_n(0), model.walls.normal_force_n(1)


def set_platen_speed(model: Model, closing_speed_m_s: float) -> None:
    model.walls.vy[0] = 0.5 * closing_speed_m_s
    model.walls.vy[1] = -0.5 * closing_speed_m_s


def side_gauges(model: Model, band_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Particles within ``band_m`` of the left and right free sides (lateral-strain gauges).

    Only particles held by at least two intact bonds count: an unbonded floater at the surface
    is pushed out by its neighbours and would read as spurious dilation.
    """
    p = model.particles
    c = model.contacts
    n = c.count
    intact = model.intact_bonds()
    nb = np.bincount(c.i[:n][intact], minlength=len(p)) + np.bincount(c.j[:n][intact], minlength=len(p))
    held = nb >= 2 if model.material.bonded else np.ones(len(p), dtype=bool)
    left = p.x - p.radius
    right = p.x + p.radius
    lo = left[held].min()
    hi = right[held].max()
    return (np.nonzero(held & (left <= lo + band_m))[0],
            np.nonzero(held & (right >= hi - band_m))[0])


def gauge_width_m(model: Model, left: np.ndarray, right: np.ndarray) -> float:
    p = model.particles
    return float(np.mean(p.x[right] + p.radius[right]) - np.mean(p.x[left] - p.radius[left]))


#: the localization index above which a UCS failure counts as localized (a band or a split
#: holding 80 % of the cracks in at most 40 % of the specimen area)
LOCALIZED_INDEX = 0.5
#: what :func:`failure_pattern` reports
FAILURE_KEYS = ("n_cracks_tensile", "n_cracks_shear", "crack_localization",
                "crack_band_angle_deg", "n_cracks_post_peak", "crack_localization_post_peak",
                "crack_band_angle_deg_post_peak")


def crack_localization(x_m, y_m, width_m: float, height_m: float, x0_m: float, y0_m: float,
                       cell_m: float) -> dict[str, float]:
    """Localization index and band angle of a crack cloud.

    The specimen's box (``x0_m``, ``y0_m``, ``width_m`` x ``height_m``) is cut into square cells
    of about ``cell_m`` [m], and ``A_80`` is the smallest fraction of cells that holds 80 % of
    the cracks. Damage spread evenly gives ``A_80 = 0.8``; a single band or axial split gives a
    small ``A_80``. The index ``1 - A_80 / 0.8`` is 0 for uniform damage and tends to 1 for a
    single narrow band. The band's orientation is the principal axis of the cracks in the
    densest cells (0 deg horizontal, 90 deg axial). NaN below 10 cracks.
    """
    x = np.asarray(x_m, dtype=float)
    y = np.asarray(y_m, dtype=float)
    if len(x) < 10:
        return {"crack_localization": math.nan, "crack_band_angle_deg": math.nan}
    nx = max(int(round(width_m / cell_m)), 1)
    ny = max(int(round(height_m / cell_m)), 1)
    ix = np.clip(((x - x0_m) / width_m * nx).astype(int), 0, nx - 1)
    iy = np.clip(((y - y0_m) / height_m * ny).astype(int), 0, ny - 1)
    counts = np.bincount(iy * nx + ix, minlength=nx * ny)
    order = np.argsort(counts)[::-1]
    cum = np.cumsum(counts[order])
    k80 = int(np.searchsorted(cum, 0.8 * len(x))) + 1
    a80 = k80 / (nx * ny)
    dense = np.isin(iy * nx + ix, order[:k80])
    xs, ys = x[dense] - x[dense].mean(), y[dense] - y[dense].mean()
    cov = np.cov(np.vstack([xs, ys]))
    w, v = np.linalg.eigh(cov)
    major = v[:, int(np.argmax(w))]
    angle = math.degrees(math.atan2(abs(major[1]), abs(major[0])))
    return {"crack_localization": float(1.0 - a80 / 0.8), "crack_band_angle_deg": float(angle)}


def failure_pattern(cracks: dict, x_m, y_m, radius_m, peak_step: int) -> dict[str, float]:
    """The failure pattern of a compression test from its crack log: counts by mode, and the
    localization index and band angle (:func:`crack_localization`, cells four mean particle
    diameters wide) of all cracks and of the cracks formed after the peak (``step >
    peak_step``).

    Why both: in rock, microcracking before the peak is spread over the specimen (acoustic
    emission locates it everywhere until near the peak, then in the growing fault: Lockner et
    al. 1991, Nature 350, 39), so the cracks of the whole test mostly measure that diffuse
    pre-peak damage. The macroscopic fracture, an axial split or a shear band, is what the
    cracks after the peak form. Measured on the Barun main job's flat-jointed steps (paper
    geometry, seed 1): all cracks 0.17-0.25, post-peak cracks 0.49-0.55 in a band at 64-68 deg
    (validation/calibration/barun_main_job/steps.md).
    """
    x = np.asarray(x_m, dtype=float)
    y = np.asarray(y_m, dtype=float)
    r = np.asarray(radius_m, dtype=float)
    x0, x1 = float(np.min(x - r)), float(np.max(x + r))
    y0, y1 = float(np.min(y - r)), float(np.max(y + r))
    cell = 8.0 * float(np.mean(r))  # four mean diameters
    cx = np.asarray(cracks.get("x_m", []), dtype=float)
    cy = np.asarray(cracks.get("y_m", []), dtype=float)
    modes = np.asarray(cracks.get("mode", []), dtype=int)
    steps = np.asarray(cracks.get("step", []), dtype=np.int64)
    post = steps > int(peak_step)
    whole = crack_localization(cx, cy, x1 - x0, y1 - y0, x0, y0, cell)
    after = crack_localization(cx[post], cy[post], x1 - x0, y1 - y0, x0, y0, cell)
    return {"n_cracks_tensile": float((modes == 1).sum()),
            "n_cracks_shear": float((modes == 2).sum()),
            "crack_localization": whole["crack_localization"],
            "crack_band_angle_deg": whole["crack_band_angle_deg"],
            "n_cracks_post_peak": float(post.sum()),
            "crack_localization_post_peak": after["crack_localization"],
            "crack_band_angle_deg_post_peak": after["crack_band_angle_deg"]}


def measurement_circle(model: Model, radius_fraction: float = 0.4) -> np.ndarray:
    """Particles whose centres lie in a circle about the specimen's centroid, of radius
    ``radius_fraction`` times the smaller specimen side (PFC's measurement circle, away from
    the free sides and the platens)."""
    p = model.particles
    x0, x1 = float(np.min(p.x - p.radius)), float(np.max(p.x + p.radius))
    y0, y1 = float(np.min(p.y - p.radius)), float(np.max(p.y + p.radius))
    cx, cy = float(np.mean(p.x)), float(np.mean(p.y))
    rad = radius_fraction * min(x1 - x0, y1 - y0)
    return np.nonzero((p.x - cx) ** 2 + (p.y - cy) ** 2 <= rad * rad)[0]


def best_fit_strain(x0, y0, x, y) -> tuple[float, float]:
    """Axial and lateral strain of the displacement field best fitted (least squares) to the
    particles' displacements from (``x0``, ``y0``) to (``x``, ``y``): ``u = A (X - Xc) + t``,
    the strain the velocities of a PFC measurement circle give (Itasca, PFC 5 "measure"
    logic: the best-fit velocity gradient of the balls in the circle; Bagi 1996). Returns
    (``eps_axial``, ``eps_lateral``) = (``-A_yy``, ``-A_xx``), compression positive."""
    x0 = np.asarray(x0, float)
    y0 = np.asarray(y0, float)
    dx, dy = np.asarray(x, float) - x0, np.asarray(y, float) - y0
    design = np.column_stack([x0 - x0.mean(), y0 - y0.mean(), np.ones_like(x0)])
    coef, *_ = np.linalg.lstsq(design, np.column_stack([dx, dy]), rcond=None)
    return float(-coef[1, 1]), float(-coef[0, 0])


def crack_counts(model: Model) -> tuple[int, int]:
    m = np.asarray(model.cracks.mode, dtype=np.int64)
    return int((m == 1).sum()), int((m == 2).sum())


def moduli_at_half_peak(axial_strain, axial_stress_mpa, lateral_strain=None) -> dict[str, float]:
    """E and nu at 50 % of the peak as in Dang et al. 2021 eqs. (2)–(3), plus tangent moduli.

    ``young_gpa`` = sigma_50 / eps_50 (the paper's secant modulus from the origin),
    ``tangent_young_gpa`` = the slope of a straight line fitted between 40 % and 60 % of the
    peak (ISRM's tangent modulus), ``poisson`` = -eps_lat,50 / eps_ax,50.
    """
    return moduli_at_fraction_of_peak(axial_strain, axial_stress_mpa, lateral_strain, 0.5)


def moduli_at_fraction_of_peak(axial_strain, axial_stress_mpa, lateral_strain=None,
                               fraction: float = 0.5) -> dict[str, float]:
    """:func:`moduli_at_half_peak` with the secant E and nu read at ``fraction`` of the peak
    instead of 50 % (the tangent moduli stay those of 40–60 %): how the reading level changes
    E and nu (``validation/paper/installation_gap.py``)."""
    eps = np.asarray(axial_strain, dtype=float)
    sig = np.asarray(axial_stress_mpa, dtype=float)
    k = int(np.argmax(sig))
    peak = float(sig[k])
    pre_e, pre_s = eps[: k + 1], sig[: k + 1]
    half = fraction * peak
    idx = int(np.searchsorted(pre_s >= half, True))  # first point at or above the level
    idx = min(max(idx, 1), len(pre_s) - 1)
    # linear interpolation of the strain at exactly that level
    s0, s1 = pre_s[idx - 1], pre_s[idx]
    w = 0.0 if s1 == s0 else (half - s0) / (s1 - s0)
    eps50 = float(pre_e[idx - 1] + w * (pre_e[idx] - pre_e[idx - 1]))
    out = {"peak_stress_mpa": peak, "peak_axial_strain": float(eps[k]),
           "young_gpa": half / eps50 / 1e3 if eps50 > 0 else math.nan,
           "secant_young_gpa": peak / float(eps[k]) / 1e3 if eps[k] > 0 else math.nan}
    band = (pre_s >= 0.4 * peak) & (pre_s <= 0.6 * peak)
    if band.sum() >= 2:
        slope = np.polyfit(pre_e[band], pre_s[band], 1)[0]
        out["tangent_young_gpa"] = float(slope / 1e3)
    else:
        out["tangent_young_gpa"] = math.nan
    if lateral_strain is not None:
        lat = np.asarray(lateral_strain, dtype=float)[: k + 1]
        lat50 = float(lat[idx - 1] + w * (lat[idx] - lat[idx - 1]))
        out["poisson"] = -lat50 / eps50 if eps50 > 0 else math.nan
        if band.sum() >= 2:
            out["tangent_poisson"] = float(-np.polyfit(pre_e[band], lat[band], 1)[0])
        else:
            out["tangent_poisson"] = math.nan
    return out


@dataclass
class LoadingRecord:
    """Histories recorded while platens load a specimen."""

    columns: dict[str, list] = field(default_factory=dict)

    def add(self, **values) -> None:
        for k, v in values.items():
            self.columns.setdefault(k, []).append(float(v))

    def arrays(self, prefix: str = "") -> dict[str, np.ndarray]:
        return {prefix + k: np.asarray(v) for k, v in self.columns.items()}


def quasi_static_checks(record: LoadingRecord, peak_index: int) -> tuple[dict[str, float], list[str]]:
    """Platen force balance and kinetic/strain energy before the peak (quasi-static checks).

    Values are taken at the measurement closest to 50 % of the peak and as the maximum over the
    pre-peak part above 20 % of the peak (the start-up transient is excluded).
    """
    stress = np.asarray(record.columns["axial_stress_mpa"])
    top = np.asarray(record.columns["top_force_n"])
    bot = np.asarray(record.columns["bottom_force_n"])
    ke = np.asarray(record.columns["kinetic_energy_j"])
    se = np.asarray(record.columns["strain_energy_j"])
    peak = stress[peak_index]
    pre = np.arange(peak_index + 1)
    loaded = pre[stress[pre] >= 0.2 * peak]
    if len(loaded) == 0:
        loaded = pre
    i50 = loaded[np.argmin(np.abs(stress[loaded] - 0.5 * peak))]
    mean_force = 0.5 * (top + bot)
    imbalance = np.abs(top - bot) / np.maximum(mean_force, 1e-300)
    energy = ke / np.maximum(se, 1e-300)
    checks = {
        "force_imbalance_at_half_peak": float(imbalance[i50]),
        "force_imbalance_max_prepeak": float(imbalance[loaded].max()),
        "kinetic_to_strain_energy_at_half_peak": float(energy[i50]),
        "kinetic_to_strain_energy_max_prepeak": float(energy[loaded].max()),
    }
    warnings = []
    if checks["force_imbalance_at_half_peak"] > 0.02:
        warnings.append(
            f"loading may be too fast: platen forces differ by "
            f"{100 * checks['force_imbalance_at_half_peak']:.1f} % at half the peak (limit 2 %)")
    if checks["kinetic_to_strain_energy_at_half_peak"] > 1e-2:
        warnings.append(
            f"loading may be too fast: kinetic/strain energy "
            f"{checks['kinetic_to_strain_energy_at_half_peak']:.2e} at half the peak (limit 1e-2)")
    return checks, warnings


def servo_to_confinement(advance_chunk: Callable[[], np.ndarray], target_pa: float,
                         tolerance: float, chunk_steps: int, max_steps: int,
                         settled_chunks: int = 4) -> tuple[int, np.ndarray, bool]:
    """A triaxial's stage 1: call ``advance_chunk()`` (advance ``chunk_steps`` steps with the
    walls servoed, return the walls' stresses [Pa]) until every stress is within ``tolerance``
    of ``target_pa`` for ``settled_chunks`` chunks in a row, or ``max_steps``. Returns the
    steps done, the last stresses and whether it settled (the caller raises, naming its test).
    2D and 3D triaxials share it, so that "confined" means the same in both."""
    done = settled = 0
    sig = np.full(1, np.nan)
    while done < max_steps:
        sig = advance_chunk()
        done += chunk_steps
        if np.max(np.abs(sig - target_pa)) / target_pa < tolerance:
            settled += 1
            if settled >= settled_chunks:
                return done, sig, True
        else:
            settled = 0
    return done, sig, False


def has_failed(model: Model) -> bool:
    """Whether the material has cracked (always true for an unbonded one).

    A load drop only counts as post-peak once it has: start-up transients of the first contacts
    (a disk touches a platen at one particle) are not failure.
    """
    return len(model.cracks) > 0 or not model.material.bonded


def stop_rule_met(model: Model, params: LabTestParams, load: float, peak_load: float,
                  strain: float) -> bool:
    """The shared stop rule: the load fell below ``stop_post_peak_fraction`` of its peak after
    cracking, or the strain reached ``max_axial_strain``."""
    if strain >= params.max_axial_strain:
        return True
    return (has_failed(model) and peak_load > 0 and strain > 0
            and load < params.stop_post_peak_fraction * peak_load)


class ConstantSchedule:
    """The platens close at ``platen_velocity_m_s`` throughout (after the ramp)."""

    def factor(self, row: dict | None) -> float:
        return 1.0


class AdaptiveSchedule:
    """Faster through the elastic stage, ``platen_velocity_m_s`` from the first crack on.

    The stage is told by a measured quantity, the crack count (bonds broken since loading
    began): while it is zero the specimen is elastic and the platens close
    ``elastic_velocity_factor`` times faster. From the chunk that records the first crack the
    factor eases linearly to 1 over ``transition_steps`` (no deceleration shock) and stays 1:
    the damage stage, the 50 %-of-peak point where E and nu are read, the peak and the
    post-peak drop all happen at ``platen_velocity_m_s``. Halving ``platen_velocity_m_s``
    halves the whole schedule (the rate-halving check).

    What it buys and what it does not (validation/quasistatic/adaptive_loading.md): on the
    paper specimen 9 % fewer steps (the first crack comes at about 25 % of the peak). A faster
    post-peak holds the load up longer and costs steps. Single runs of the paper specimen are
    chaotic: closing 1 % faster at constant speed moved UCS by +7 % and nu by +8 %, so a
    one-run comparison cannot resolve the 2 % of the rate-halving rule.
    """

    def __init__(self, params: LabTestParams, n_cracks_at_start: int = 0):
        self.n0 = int(n_cracks_at_start)  # e.g. cracks of a triaxial test's confinement stage
        self.fast = float(params.elastic_velocity_factor)
        self.transition = int(params.transition_steps)
        self.chunk = int(params.chunk_steps)
        self.eased = 0  # steps since the first crack
        self.cracked = False

    def factor(self, row: dict | None) -> float:
        if row is not None and not self.cracked and \
                row["n_cracks_tensile"] + row["n_cracks_shear"] > self.n0:
            self.cracked = True
        if not self.cracked:
            return self.fast
        if self.eased >= self.transition:
            return 1.0
        self.eased += self.chunk
        w = min(1.0, self.eased / self.transition)
        return self.fast + (1.0 - self.fast) * w


def velocity_schedule(params: LabTestParams, n_cracks_at_start: int = 0):
    """The platen-velocity schedule of ``params.loading``: an object whose ``factor(row)``
    multiplies ``platen_velocity_m_s`` for the next chunk, given the last measurement (``None``
    before the first)."""
    if params.loading == "constant":
        return ConstantSchedule()
    return AdaptiveSchedule(params, n_cracks_at_start)


class FrameSampler:
    """``n`` frames at regular axial-strain intervals over a loading whose end is not known in
    advance.

    Candidates are captured whenever the strain has grown by ``spacing`` since the last one;
    when more than ``4 n`` are held the spacing doubles and every other candidate goes, so the
    pool always spans the loading at a spacing of at most a quarter of the final interval (and
    holds at most ``4 n + 2`` frames). :meth:`finish` adds the end state and keeps, for each
    target strain ``i eps_end / (n - 1)``, ``i = 0 .. n-1``, the nearest candidate: the first is
    the start (``"start"``), the last the end (``"end"``), the others ``"f1"``, ``"f2"``, ...
    ``n = 1`` keeps the start only; ``n = 0`` none.
    """

    def __init__(self, n: int, model: Model):
        self.n = int(n)
        self.pool: list[Frame] = []
        self.spacing = 1e-6
        if self.n:
            self.pool.append(Frame.capture(model, "start", 0.0))

    def offer(self, model: Model, strain: float) -> None:
        if self.n < 3 or strain < self.pool[-1].axial_strain + self.spacing:
            return
        self.pool.append(Frame.capture(model, "", strain))
        while len(self.pool) > 4 * self.n:
            self.spacing *= 2.0
            kept = [self.pool[0]]
            for f in self.pool[1:]:
                if f.axial_strain >= kept[-1].axial_strain + self.spacing:
                    kept.append(f)
            self.pool = kept

    def finish(self, model: Model, end_strain: float) -> list[Frame]:
        if self.n == 0:
            return []
        if self.n == 1:
            return [self.pool[0]]
        pool = self.pool + [Frame.capture(model, "end", end_strain)]
        strains = np.array([f.axial_strain for f in pool])
        chosen = [0]
        for i in range(1, self.n - 1):
            target = i * float(end_strain) / (self.n - 1)
            order = np.argsort(np.abs(strains - target), kind="stable")
            k = next((int(o) for o in order if o > chosen[-1] and o < len(pool) - 1), None)
            if k is not None:
                chosen.append(k)
        chosen.append(len(pool) - 1)
        out = []
        for j, k in enumerate(chosen):
            f = pool[k]
            if 0 < j < len(chosen) - 1:
                f.label = f"f{j}"
            out.append(f)
        return out


def load_between_platens(model: Model, params: LabTestParams, test_name: str,
                         progress: Progress, stress_area_m2: float,
                         lateral: Callable[[Model], float] | None = None,
                         servo_update: Callable[[Model], None] | None = None,
                         stress_offset_mpa: float = 0.0,
                         extra: Callable[[Model], dict[str, float]] | None = None,
                         ) -> tuple[LoadingRecord, list[Frame]]:
    """Close the platens (at the speeds of :func:`velocity_schedule`) until the post-peak stop
    rule fires.

    Records, per measurement: axial strain (from the platen gap), axial stress (mean platen
    force over ``stress_area_m2``), lateral strain (from ``lateral``), crack counts, energies and
    both platen forces, the closing speed of the chunk (``platen_velocity_m_s``) and the
    columns ``extra`` returns. Frames: ``params.frames`` of them at regular axial-strain
    intervals from the start to the end of loading (:class:`FrameSampler`), plus one labelled
    ``peak`` at the peak stress when ``frames >= 3``. ``stress_offset_mpa`` is subtracted from
    the stop rule (deviator for triaxial).
    """
    record = LoadingRecord()
    gap0 = platen_gap_m(model)
    sampler = FrameSampler(params.frames, model)
    peak = -math.inf
    peak_strain = 0.0
    peak_frame: Frame | None = None
    steps_done = 0
    schedule = velocity_schedule(params, len(model.cracks))
    factor = schedule.factor(None)
    while True:
        # velocity ramp (PFC practice, avoids a start-up shock wave)
        ramp = 1.0 if params.ramp_steps == 0 else min(1.0, (steps_done + 1) / params.ramp_steps)
        speed = ramp * factor * params.platen_velocity_m_s
        set_platen_speed(model, speed)
        if servo_update is not None:
            servo_update(model)
        model.advance(params.chunk_steps)
        steps_done += params.chunk_steps
        bot, top = platen_forces_n(model)
        stress = 0.5 * (top + bot) / stress_area_m2 / 1e6
        strain = (gap0 - platen_gap_m(model)) / gap0
        nt, ns = crack_counts(model)
        row = dict(axial_strain=strain, axial_stress_mpa=stress, top_force_n=top,
                   bottom_force_n=bot, n_cracks_tensile=nt, n_cracks_shear=ns,
                   kinetic_energy_j=model.kinetic_energy_j(),
                   strain_energy_j=model.strain_energy_j(), step=model.step, time_s=model.time_s,
                   platen_velocity_m_s=speed)
        if lateral is not None:
            row["lateral_strain"] = lateral(model)
        if extra is not None:
            row.update(extra(model))
        record.add(**row)
        sampler.offer(model, strain)
        progress.update(test_name, strain, stress)
        if stress > peak:
            peak = stress
            peak_strain = strain
            if params.frames >= 3:
                peak_frame = Frame.capture(model, "peak", strain)
        factor = schedule.factor(row)
        dev = stress - stress_offset_mpa
        dev_peak = peak - stress_offset_mpa
        if stop_rule_met(model, params, dev, dev_peak, strain):
            break
        if has_failed(model) and stress < peak and \
                strain >= params.post_peak_strain_factor * peak_strain > 0:
            break
    frames = sampler.finish(model, record.columns["axial_strain"][-1])
    if peak_frame is not None:  # in strain order among the regular ones
        pos = next((k for k, f in enumerate(frames) if f.axial_strain > peak_frame.axial_strain),
                   max(len(frames) - 1, 0))
        frames.insert(pos, peak_frame)
    return record, frames


def finish_result(test: str, params: BaseModel, model: Model, specimen: Specimen,
                  curves: dict, summary: dict, checks: dict, warnings: list, frames: list,
                  started_s: float, bonds_initial: int) -> TestResult:
    """The :class:`TestResult` of a single-stage test, with the entries every test reports
    (final crack counts by mode, initial bonds, particles, timestep) added to ``summary``."""
    import time

    summary = dict(summary)
    summary.setdefault("n_cracks_tensile", float(curves["n_cracks_tensile"][-1]))
    summary.setdefault("n_cracks_shear", float(curves["n_cracks_shear"][-1]))
    summary.update(n_bonds_initial=float(bonds_initial), n_particles=float(specimen.n_particles),
                   timestep_s=model.timestep_s)
    return TestResult(test, params.model_dump(), curves, summary, model.cracks.as_arrays(),
                      checks, warnings, frames, dict(specimen.info),
                      time.perf_counter() - started_s, model.step)


def n_bonds(model: Model) -> int:
    return model.n_bonds_intact()
