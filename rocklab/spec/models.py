"""The run spec: specimens, a material (a named contact model), lab tests and run options.

Validation happens once, here, at the boundary. The envelope is a pydantic model built from the
plugin registries: each lab test's and contact model's own ``Params`` (frozen,
``extra="forbid"``) becomes a member of a discriminated union keyed by ``test:`` or ``model:``,
so an error reads ``specs/x.yaml:12: tests[1].brazilian.platen_velocity_m_s: must be > 0``.

Example::

    schema_version: 1
    name: barun-dolomite
    specimens:
      rect: {shape: rectangle, length_mm: 80, width_mm: 40, r_min_mm: 0.3, r_ratio: 1.66}
      disk: {shape: disk, diameter_mm: 40}
    material:
      model: parallel_bond
      emod_gpa: 17.5
      ...
    tests:
      - {test: ucs, specimen: rect}
      - {test: brazilian, specimen: disk}
      - {test: triaxial, specimen: rect, confining_mpa: [5, 10, 20]}
    run: {damping: 0.7, seed: 1}
"""
from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, create_model, model_validator

from rocklab import plugins
from rocklab.genesis.specimen import SpecimenSpec
from rocklab.genesis.specimen3d import Specimen3Spec
from rocklab.jsonio import spec_sha256
from rocklab.spec.loader import HIDDEN_TAGS, SpecError, SpecIssue, load_yaml, validate

MAX_THREADS = 1024
"""Most engine threads a run may ask for (far beyond any core count; more is a typo)."""

MAX_PARTICLES = 2_000_000
"""Most particles a specimen may need (about 1 GB of engine state); beyond is a typo."""


#: the specimen shapes of the 3D engine (:class:`rocklab.genesis.specimen3d.Specimen3Spec`); a
#: spec selects 3D by naming one of them (issue 31 item 3)
SHAPES_3D = ("cylinder", "prism", "disk3d")


def _specimen_dimension(value: Any) -> str:
    shape = value.get("shape", "rectangle") if isinstance(value, dict) \
        else getattr(value, "shape", "rectangle")
    return HIDDEN_TAGS[1] if shape in SHAPES_3D else HIDDEN_TAGS[0]


#: a specimen of either engine: the 2D :class:`SpecimenSpec` (rectangle, disk; the default) or
#: the 3D :class:`Specimen3Spec` (cylinder, prism, disk3d), chosen by ``shape``
AnySpecimen = Annotated[Union[Annotated[SpecimenSpec, Tag(HIDDEN_TAGS[0])],
                              Annotated[Specimen3Spec, Tag(HIDDEN_TAGS[1])]],
                        Discriminator(_specimen_dimension)]


def is_3d(specimen: Any) -> bool:
    """Whether a specimen spec is one of the 3D engine's."""
    return isinstance(specimen, Specimen3Spec)


def estimated_particles(s: SpecimenSpec | Specimen3Spec) -> float:
    """Particles (disks or spheres) a specimen needs: solid area over the mean disk's area in
    2D, solid volume over the mean sphere's volume in 3D."""
    import math

    r_mean_mm = s.r_min_mm * (1 + s.r_ratio) / 2
    if is_3d(s):
        sizes = s.sizes_mm()
        if s.shape == "prism":
            volume_mm3 = sizes[0] * sizes[1] * sizes[2]
        else:
            volume_mm3 = math.pi * sizes[0] ** 2 / 4 * sizes[1]
        return volume_mm3 * (1 - s.porosity) / (4.0 / 3.0 * math.pi * r_mean_mm**3)
    if s.shape == "rectangle":
        area_mm2 = (s.length_mm or 0.0) * (s.width_mm or 0.0)
    else:
        area_mm2 = math.pi * (s.diameter_mm or 0.0) * (s.diameter_mm or 0.0) / 4
    return area_mm2 * (1 - s.porosity) / (math.pi * r_mean_mm**2)


def _check_specimen_size(name: str, s: SpecimenSpec | Specimen3Spec) -> None:
    n = estimated_particles(s)
    if n > MAX_PARTICLES:
        size = "length_mm" if s.shape in ("rectangle", "cylinder", "prism") and s.length_mm \
            else "width_mm" if s.shape == "prism" else "diameter_mm"
        raise ValueError(
            f"specimens.{name}.{size}: the specimen would need about {n:.3g} particles of "
            f"r_min_mm {s.r_min_mm:g}; at most {MAX_PARTICLES} are allowed (got {size} "
            f"{getattr(s, size):g})")


class RunOptions(BaseModel):
    """Numerical controls shared by every test of a run."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    damping: float = Field(0.7, ge=0, lt=1, description="Cundall local damping alpha [-]")
    timestep_safety: float = Field(0.8, gt=0, le=1, description="fraction of the critical step")
    fixed_timestep_s: float = Field(0.0, ge=0, description="fixed timestep, 0 = automatic [s]")
    seed: int = Field(1, ge=0, le=2**63 - 1, description="seed of per-bond strength draws")
    packing_seeds: Optional[list[Annotated[int, Field(ge=0, le=2**63 - 1)]]] = Field(
        None, min_length=1, max_length=32,
        description="replicate the lab programme on these packing seeds (each specimen's seed "
                    "replaced; bond draws seeded alike); properties are reported as mean and "
                    "sample sd over them")
    velocity_limit_m_s: float = Field(200.0, gt=0,
                                      description="particle speed treated as a blow-up [m/s]")
    threads: int = Field(
        1, ge=1, le=MAX_THREADS, strict=True,
        description="numba threads of each lab test's engine (1: the serial kernel; n > 1: the "
                    "threaded force phase, the same numbers for any n > 1, for one large "
                    "specimen; the tests then share the cores, one worker per n of them)")
    envelope_fit: Literal["with_ucs", "triaxial_only"] = Field(
        "with_ucs",
        description="the rock's theta and C: Mohr-Coulomb line through the UCS (at sigma_3 = 0) "
                    "and the triaxial peaks, as Dang et al. 2021 fit them, or through the "
                    "triaxial peaks alone")


class MeasuredRef(BaseModel):
    """Measured values to compare with (a data set folder, relative to the spec file)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    dataset: str = Field(description="path of a data set folder (lab-dataset format)")


def _tagged(name: str, params_cls: type[BaseModel], key: str) -> type[BaseModel]:
    return create_model(f"{name}", __base__=params_cls, **{key: (Literal[name], ...)})


def build_run_model() -> type[BaseModel]:
    """The run-spec model, with tests and materials drawn from the installed plugins."""
    tests = [_tagged(n, plugins.labtests.get(n).Params, "test") for n in plugins.labtests.names()]
    mats = [_tagged(n, plugins.contact_models.get(n).Params, "model")
            for n in plugins.contact_models.names()]
    test_union = Annotated[Union[tuple(tests)], Field(discriminator="test")] if len(tests) > 1 \
        else tests[0]
    mat_union = Annotated[Union[tuple(mats)], Field(discriminator="model")] if len(mats) > 1 \
        else mats[0]

    class _Checks(BaseModel):
        @model_validator(mode="after")
        def _specimens_exist(self):
            from rocklab.contact.law import si_problems

            # a plugin's Params that does not derive from MaterialParams: the same SI check
            for field, problem in si_problems(self.material):
                raise ValueError(f"material.{self.material.model}.{field}: {problem} (got "
                                 f"{getattr(self.material, field)!r})")
            for name, s in self.specimens.items():
                _check_specimen_size(name, s)
            for k, t in enumerate(self.tests):
                if t.specimen not in self.specimens:
                    raise ValueError(
                        f"tests[{k}].{t.test}.specimen: unknown specimen {t.specimen!r}; "
                        f"defined: {', '.join(self.specimens) or '(none)'}")
                test = plugins.labtests.get(t.test)
                specimen = self.specimens[t.specimen]
                have = specimen.shape
                if is_3d(specimen):
                    _check_3d_test(k, t, test, have)
                    continue
                shape = getattr(test, "shape", None)
                if shape and have != shape:
                    raise ValueError(
                        f"tests[{k}].{t.test}.specimen: the {t.test} test needs a {shape} "
                        f"specimen, {t.specimen!r} is a {have}")
            if any(is_3d(s) for s in self.specimens.values()):
                _check_3d_material(self.material, self.specimens)
            return self

    return create_model(
        "RunSpec",
        __base__=_Checks,
        __config__=ConfigDict(extra="forbid", frozen=True),
        schema_version=(Literal[1], 1),
        name=(str, Field(pattern=r"^[A-Za-z0-9_.-]+$")),
        description=(str, ""),
        specimens=(dict[str, AnySpecimen], ...),
        material=(mat_union, ...),
        tests=(list[test_union], Field(min_length=1)),
        run=(RunOptions, RunOptions()),
        measured=(MeasuredRef | None, None),
    )


def _check_3d_test(k: int, entry: BaseModel, test: Any, shape: str) -> None:
    """A test on a 3D specimen of ``shape``: the plugin has a 3D form (``in_3d``, else it is 2D
    only), for that shape, and none of its 2D-only parameters is set (``in_3d.two_d_only``,
    those the 3D procedure has no use for, :mod:`rocklab.labtests.ucs3d`)."""
    form = getattr(test, "in_3d", None)
    if form is None:
        raise ValueError(f"tests[{k}].{entry.test}.specimen: the {entry.test} test has no 3D "
                         f"form yet, {entry.specimen!r} is a {shape}")
    if form.shape != shape:
        raise ValueError(f"tests[{k}].{entry.test}.specimen: the {entry.test} test needs a "
                         f"{form.shape} specimen in 3D, {entry.specimen!r} is a {shape}")
    for field in form.two_d_only:
        if field in entry.model_fields_set:
            raise ValueError(
                f"tests[{k}].{entry.test}.{field}: not available on a 3D specimen "
                f"({entry.specimen!r} is a {shape}); remove it (got "
                f"{getattr(entry, field)!r})")


def _check_3d_material(material: BaseModel, specimens: dict) -> None:
    """A spec with 3D specimens: its contact model has a 3D form (``model3d``), its
    parameters valid there, and no 2D specimen beside them (one material, one engine)."""
    info = plugins.contact_models.info(material.model)
    flat = [n for n, s in specimens.items() if not is_3d(s)]
    solid = [n for n, s in specimens.items() if is_3d(s)]
    if flat:
        raise ValueError(
            f"specimens.{flat[0]}: a {specimens[flat[0]].shape} (2D) beside the 3D specimen "
            f"{solid[0]!r} ({specimens[solid[0]].shape}); a spec runs one engine: make every "
            "specimen 2D (rectangle, disk) or 3D (cylinder, prism, disk3d)")
    from rocklab.contact.law import model3d_of

    model3d = model3d_of(info.obj)
    if model3d is None:
        have = [n for n in plugins.contact_models.names()
                if model3d_of(plugins.contact_models.get(n)) is not None]
        raise ValueError(
            f"material.model: {material.model!r} has no 3D form yet, and specimen "
            f"{solid[0]!r} is a {specimens[solid[0]].shape}; 3D contact models: "
            f"{', '.join(have) or '(none)'}")
    model3d.Params(**material.model_dump(exclude={"model"}))  # its own 3D limits


def run_schema() -> dict:
    """JSON Schema of run specs (for editors: ``# yaml-language-server: $schema=...``)."""
    return build_run_model().model_json_schema()


def _check_plugin_names(data: Any, path: str, linemap) -> None:
    """Unknown plugin names get an error listing the available ones (before pydantic's)."""
    issues = []
    if isinstance(data, dict):
        for k, t in enumerate(data.get("tests") or []):
            if isinstance(t, dict) and "test" in t and t["test"] not in plugins.labtests.names():
                issues.append(SpecIssue(path, linemap.nearest(("tests", k, "test")),
                                        f"tests[{k}].test",
                                        f"unknown lab test {t['test']!r}; available: "
                                        f"{', '.join(plugins.labtests.names())}"))
        mat = data.get("material")
        if isinstance(mat, dict) and "model" in mat and \
                mat["model"] not in plugins.contact_models.names():
            issues.append(SpecIssue(path, linemap.nearest(("material", "model")), "material.model",
                                    f"unknown contact model {mat['model']!r}; available: "
                                    f"{', '.join(plugins.contact_models.names())}"))
    if issues:
        raise SpecError.from_issues(issues)


#: keys only a study file has (:class:`rocklab.study.spec.StudySpec`), none of them a run spec's
STUDY_KEYS = ("design", "base_spec", "base", "mapping", "replicates", "responses")


def _not_a_study(data: Any, path: str, linemap) -> None:
    """A study file given where a run spec is meant: one error saying so (not one per key)."""
    if not isinstance(data, dict):
        return
    keys = [k for k in STUDY_KEYS if k in data]
    if "design" in keys or "base_spec" in keys or "base" in keys:
        raise SpecError(path, linemap.nearest((keys[0],)), "",
                        f"this is a study file (it has {', '.join(k + ':' for k in keys)}), not "
                        f"a run spec: use `rocklab study run {path} --out DIR`")


def load_run_spec(path: str | Path):
    """Load and validate a run spec file; raises :class:`SpecError` naming file, line, field.

    A study file gets one error saying so (``rocklab study run`` runs it)."""
    data, linemap = load_yaml(path)
    _not_a_study(data, str(path), linemap)
    _check_plugin_names(data, str(path), linemap)
    return validate(build_run_model(), data, str(path), linemap)


def load_material_spec(path: str | Path, model: str | None = None) -> dict[str, Any]:
    """The ``material:`` of a run or material spec, checked, as given (``model`` dropped).

    Errors are :class:`SpecError` with file, line and field, as for a run spec. ``model``
    requires that contact model (``parallel_bond`` for calibration and diagnosis).
    """
    data, linemap = load_yaml(path)
    file = str(path)
    if not isinstance(data, dict) or not isinstance(data.get("material"), dict):
        raise SpecError(file, linemap.nearest(("material",)), "material",
                        "missing: the file needs a 'material:' mapping (model: and its parameters)")
    mat = data["material"]
    mat.setdefault("model", model or "parallel_bond")
    _check_plugin_names({"material": mat}, file, linemap)
    if model is not None and mat["model"] != model:
        raise SpecError(file, linemap.nearest(("material", "model")), "material.model",
                        f"must be {model!r} here (got {mat['model']!r})")
    info = plugins.contact_models.info(mat["model"])
    wrapper = create_model("MaterialSpec", __config__=ConfigDict(extra="ignore"),
                           material=(_tagged(mat["model"], info.obj.Params, "model"), ...))
    validate(wrapper, {"material": mat}, file, linemap)
    return {k: v for k, v in mat.items() if k != "model"}


def material_model(path: str | Path) -> str:
    """The ``material.model`` a run or material spec names (``parallel_bond`` if none)."""
    data, _ = load_yaml(Path(path))
    mat = data.get("material") if isinstance(data, dict) else None
    return mat.get("model", "parallel_bond") if isinstance(mat, dict) else "parallel_bond"


def spec_genesis(path: str | Path) -> dict[str, Any]:
    """The genesis options (:data:`rocklab.genesis.specimen.GENESIS_FIELDS` that differ from
    the defaults) of a run spec's specimens; {} for a material spec. Every specimen must agree:
    a calibration or a diagnosis applies one set to the rectangles and the disk alike.

    Raises
    ------
    SpecError
        A specimen is not valid, or two specimens differ in a genesis option (file, line,
        field and value named).
    """
    from rocklab.genesis.specimen import genesis_options

    data, linemap = load_yaml(Path(path))
    file = str(path)
    specimens = data.get("specimens") if isinstance(data, dict) else None
    if not isinstance(specimens, dict) or not specimens:
        return {}
    specs = {}
    for name, body in specimens.items():
        if isinstance(body, dict) and body.get("shape") in SHAPES_3D:
            raise SpecError(file, linemap.nearest(("specimens", name, "shape")),
                            f"specimens.{name}.shape",
                            f"= {body['shape']!r}: a 3D specimen; a calibration or a diagnosis "
                            "runs the 2D lab programme only so far (issue 31)")
        try:
            specs[name] = SpecimenSpec(**body)
        except Exception as exc:  # the spec loader gives the full message; keep it short here
            raise SpecError(file, linemap.nearest(("specimens", name)), f"specimens.{name}",
                            f"specimen {name!r} is not a valid specimen: {exc}") from None
    first_name = next(iter(specs))
    first = genesis_options(specs[first_name], defaults_dropped=False)
    for name, spec in specs.items():
        options = genesis_options(spec, defaults_dropped=False)
        diff = [k for k in options if options[k] != first[k]]
        if diff:
            raise SpecError(file, linemap.nearest(("specimens", name, diff[0])),
                            f"specimens.{name}.{diff[0]}",
                            f"= {options[diff[0]]!r}: specimens {first_name!r} and {name!r} "
                            f"differ in {', '.join(diff)}; a calibration or a diagnosis applies "
                            "one genesis to every specimen")
    return genesis_options(specs[first_name])


def spec_hash(spec: BaseModel) -> str:
    """SHA-256 of the resolved spec (defaults filled in), for provenance: the canonical JSON
    hash of :func:`rocklab.jsonio.spec_sha256`, the one spec hash. ``run.threads`` enters only
    when it is not 1 (the threaded kernel's last bits may differ from the serial one's), so
    specs keep the hash they had before the field existed."""
    data = spec.model_dump(mode="json")
    run = data.get("run")
    if isinstance(run, dict) and run.get("threads") == 1:
        # the default serial kernel: the hash of every spec written before the field existed
        del run["threads"]
    return spec_sha256(data)
