"""The study spec: a base run spec, a design, a factor mapping, replicates and responses.

A study runs one base run spec (:mod:`rocklab.spec.models`) many times, each time with some
material parameters set from a row of an experimental design (:mod:`rocklab.study.design`) and
the specimens packed with a replicate's seed. Everything is checked here, before any simulation
starts; every problem is a :class:`~rocklab.spec.loader.SpecError` naming the study file, the
line and the field, e.g. ``specs/s.yaml:14: design.factors.mu: factor 'mu' has 3 levels but
column 7 of L32(4^9) has 4``.

Example (Dang et al. 2021, Tables 4 and 5)::

    schema_version: 1
    name: l32-paper
    base_spec: barun_dolomite_paper_step6.yaml   # relative to this file (or `base:` inline)
    design:
      kind: orthogonal                           # | full_factorial | latin_hypercube
      array: L32(4^9)
      rows: paper_table5                         # the paper's own run order (default: pydoe3)
      factors:                                   # factor -> levels (column order = array order)
        Ec_GPa: [5, 15, 25, 35]
        ...
    mapping:                                     # factor -> material parameter of the base spec
      Ec_GPa: emod_gpa
      ...
    replicates: 1                                # or {count: 3, seeds: [1, 2, 3]}
    responses: [ucs_mpa, tensile_strength_mpa, young_gpa, poisson, friction_angle_deg,
                cohesion_mpa]
    options: {hdf5: false, retries: 1}

Designs
-------
``orthogonal``      ``array`` names an array of :func:`~rocklab.study.design.orthogonal_array`;
                    factors take its columns in order (unused trailing columns are dropped).
                    ``rows: paper_table5`` uses the rows of the paper's Table 5 instead (an
                    L32(4^9) in the paper's run order); factors are then matched by name.
``full_factorial``  every combination of the factors' levels (first factor fastest).
``latin_hypercube`` ``n`` points, ``seed``, factors ``name: [low, high]``.
``table``           ``csv`` names a CSV file (relative to the study file): one row per point,
                    one numeric column per factor (``factors`` picks columns; default all).

Replicates
----------
Replicate ``r`` packs every specimen of the base spec with seed ``seeds[r]``; by default the
seeds are ``s0, s0 + 1, ...`` with ``s0`` the seed of the base spec's first specimen, so the
first replicate is the base spec's own packing.

Mapping
-------
A factor maps to a parameter of the base spec's contact model (``ParallelBondParams`` fields such
as ``emod_gpa``); a factor already named like a material parameter needs no mapping. A factor
mapped to ``specimens.<field>`` sets that genesis field of every specimen of the base spec
(:data:`SPECIMEN_TARGETS`: ``porosity``, ``installation_stress_mpa``,
``installation_gap_ratio``, ``packing_emod_gpa``), so a study can vary how specimens are made.

Specimens
---------
``specimens:`` sets genesis fields on every specimen of the base spec before it is validated,
for the whole study: ``specimens: {genesis: servo}`` runs a base spec written for the ``pfc5``
preset on the servo genesis with its defaults (the preset is resolved after the override, so
none of its fields remain). Only :data:`rocklab.genesis.specimen.GENESIS_FIELDS` may be set.
"""
from __future__ import annotations

import copy
import csv
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import numpy as np
import pandas as pd
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from rocklab import plugins
from rocklab.spec.loader import LineMap, SpecError, SpecIssue, format_path, load_yaml, validate

__all__ = [
    "RESPONSES",
    "StudySpec",
    "OrthogonalDesign",
    "FullFactorialDesign",
    "LatinHypercubeDesign",
    "TableDesign",
    "Replicates",
    "StudyOptions",
    "PlannedRun",
    "ResolvedStudy",
    "load_study",
    "resolve_study",
    "paper_table4_levels",
    "run_id_of",
]


def _responses() -> dict[str, tuple[str, ...]]:
    from rocklab.runner import property_sources

    return {prop: tuple(test for test, _ in sources)
            for prop, sources in property_sources().items()}


#: response name -> the lab tests that produce it (their ``produces`` declarations,
#: :func:`rocklab.runner.property_sources`)
RESPONSES: dict[str, tuple[str, ...]] = _responses()

_NAME = r"^[A-Za-z0-9_.-]+$"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class OrthogonalDesign(_Strict):
    """A named orthogonal array with the physical levels of each factor."""

    kind: Literal["orthogonal"]
    array: str = Field(description="orthogonal array, e.g. 'L32(4^9)' (Dang et al. 2021 Table 5)")
    rows: Literal["pydoe3", "paper_table5"] = Field(
        "pydoe3", description="row source: pyDOE3's catalogue, or the paper's Table 5 run order")
    factors: dict[str, list[float]] = Field(
        min_length=1, description="factor -> its levels, lowest code first")


class FullFactorialDesign(_Strict):
    """Every combination of the factors' levels."""

    kind: Literal["full_factorial"]
    factors: dict[str, list[float]] = Field(min_length=1, description="factor -> its levels")


class LatinHypercubeDesign(_Strict):
    """A Latin hypercube sample of ``n`` points within bounds."""

    kind: Literal["latin_hypercube"]
    n: int = Field(ge=1, description="number of design points")
    seed: int = Field(1, ge=0, description="seed of the sample (same seed, same points)")
    factors: dict[str, tuple[float, float]] = Field(
        min_length=1, description="factor -> [low, high]")


class TableDesign(_Strict):
    """Design points given as a table: one CSV row per point, one numeric column per factor
    (a design made elsewhere, or a crossing of designs, e.g. genesis options x the paper's
    reference runs)."""

    kind: Literal["table"]
    csv: str = Field(description="CSV file of the design points, relative to the study file")
    factors: list[str] | None = Field(
        None, min_length=1, description="the columns that are factors (default: every column)")


Design = Annotated[Union[OrthogonalDesign, FullFactorialDesign, LatinHypercubeDesign,
                         TableDesign], Field(discriminator="kind")]


class Replicates(_Strict):
    """Repetitions of every design point with a different packing seed."""

    count: int = Field(1, ge=1, description="replicates per design point")
    seeds: list[int] | None = Field(
        None, description="packing seed of each replicate (default s0, s0+1, ...)")


class StudyOptions(_Strict):
    """How runs are executed and stored."""

    retries: int = Field(1, ge=0, le=5, description="retries of a failing run")
    hdf5: bool = Field(False, description="also keep runs/<run_id>.h5 (rocklab.results.store)")


class StudySpec(_Strict):
    """A study file, as written (see the module docstring)."""

    schema_version: Literal[1] = 1
    name: str = Field(pattern=_NAME)
    description: str = ""
    base_spec: str | None = Field(None, description="run spec file, relative to the study file")
    base: dict[str, Any] | None = Field(None, description="the run spec inline (instead)")
    design: Design
    mapping: dict[str, str] = Field(
        default_factory=dict,
        description="design factor -> material parameter, or specimens.<genesis field>")
    replicates: Union[int, Replicates] = Field(Replicates(),
                                              description="count, or {count, seeds}")
    responses: list[str] = Field(min_length=1, description="macro-properties to record")
    specimens: dict[str, Any] = Field(
        default_factory=dict,
        description="genesis fields set on every specimen of the base spec, e.g. "
                    "{genesis: servo}")
    options: StudyOptions = StudyOptions()

    @field_validator("replicates")
    @classmethod
    def _replicates(cls, v):
        if isinstance(v, int):
            if v < 1:
                raise ValueError("must be >= 1")
            return Replicates(count=v)
        return v


# ---------------------------------------------------------------------------------------------
# resolution: the run plan


@dataclass(frozen=True)
class PlannedRun:
    """One run of a study: a design row, a replicate, and the run spec that results."""

    run_id: str
    design_row: int          # 1-based, as the paper numbers its runs
    replicate: int           # 1-based
    seed: int                # packing seed of every specimen
    factors: dict[str, float]
    material: dict[str, float]
    spec: dict               # the resolved run spec (plain JSON data)

    def as_dict(self) -> dict:
        return {"run_id": self.run_id, "design_row": self.design_row,
                "replicate": self.replicate, "seed": self.seed, "factors": dict(self.factors),
                "material": dict(self.material), "spec": self.spec}

    @classmethod
    def from_dict(cls, d: dict) -> "PlannedRun":
        return cls(d["run_id"], int(d["design_row"]), int(d["replicate"]), int(d["seed"]),
                   dict(d["factors"]), dict(d["material"]), d["spec"])


@dataclass
class ResolvedStudy:
    """A validated study with its plan of runs.

    Attributes
    ----------
    spec : StudySpec
        As validated.
    base : dict
        The resolved base run spec (defaults filled in), plain data.
    design : pandas.DataFrame
        One row per design point, one column per factor (physical values).
    mapping : dict
        Factor -> material parameter (identity entries included).
    seeds : list of int
        Packing seed of each replicate.
    runs : list of PlannedRun
    source : str
        The study file (or ``"<inline>"``).
    base_source : str
        The base spec file (or ``"<inline>"``).
    """

    spec: StudySpec
    base: dict
    design: pd.DataFrame
    mapping: dict[str, str]
    seeds: list[int]
    runs: list[PlannedRun] = field(default_factory=list)
    source: str = "<inline>"
    base_source: str = "<inline>"

    @property
    def factors(self) -> list[str]:
        return list(self.design.columns)

    @property
    def responses(self) -> list[str]:
        return list(self.spec.responses)

    def resolved_dict(self) -> dict:
        """The study spec with the base spec inlined and resolved (what the store keeps)."""
        d = self.spec.model_dump(mode="json", exclude_none=True)
        d.pop("base_spec", None)
        d["base"] = copy.deepcopy(self.base)
        d["replicates"] = {"count": len(self.seeds), "seeds": list(self.seeds)}
        d["mapping"] = dict(self.mapping)
        return d


def run_id_of(design_row: int, replicate: int) -> str:
    """``d001_r1``: stable id of design row ``design_row`` (1-based), replicate (1-based)."""
    return f"d{design_row:03d}_r{replicate}"


def paper_table4_levels() -> dict[str, list[float]]:
    """Factor levels of Dang et al. (2021), Table 4, as ``{factor: [level1 .. level4]}``."""
    from rocklab.data.reference import paper_table

    t = paper_table("table4")
    cols = [c for c in t.columns if c.startswith("level")]
    return {str(r["factor"]): [float(r[c]) for c in cols] for _, r in t.iterrows()}


def _issue(file: str, lines: LineMap, loc: tuple, message: str) -> SpecIssue:
    return SpecIssue(file, lines.nearest(loc), format_path(loc), message, loc=loc)


def _fail(file: str, lines: LineMap, loc: tuple, message: str) -> None:
    raise SpecError.from_issues([_issue(file, lines, loc, message)])


def _sub_linemap(lines: LineMap, prefix: tuple) -> LineMap:
    n = len(prefix)
    return LineMap({k[n:]: v for k, v in lines._lines.items() if k[:n] == prefix})


def _load_base(spec: StudySpec, file: str, lines: LineMap, study_dir: Path) -> tuple[Any, str]:
    """The validated base run spec model and where it came from."""
    from rocklab.spec.models import _check_plugin_names, build_run_model, load_run_spec

    if (spec.base_spec is None) == (spec.base is None):
        _fail(file, lines, (), "give exactly one of 'base_spec' (a run spec file) or 'base' "
                               "(the run spec inline)")
    from rocklab.genesis.specimen import GENESIS_FIELDS

    for k in spec.specimens:
        if k not in GENESIS_FIELDS:
            _fail(file, lines, ("specimens", k),
                  f"{k!r} is not a genesis field; available: {', '.join(GENESIS_FIELDS)}")

    def overridden(data):
        # the study's genesis fields replace the base spec's before it is validated, so a
        # preset named in the base (genesis: pfc5) does not leave its fields behind
        if spec.specimens and isinstance(data, dict) and isinstance(data.get("specimens"), dict):
            data = copy.deepcopy(data)
            for s in data["specimens"].values():
                if isinstance(s, dict):
                    s.update(copy.deepcopy(spec.specimens))
        return data

    if spec.base_spec is not None:
        path = Path(spec.base_spec)
        if not path.is_absolute():
            path = study_dir / path
        if not path.exists():
            _fail(file, lines, ("base_spec",), f"base spec file not found: {path}")
        if not spec.specimens:
            return load_run_spec(path), str(path)
        data, base_lines = load_yaml(path)
        _check_plugin_names(data, str(path), base_lines)
        try:
            return validate(build_run_model(), overridden(data), str(path), base_lines), str(path)
        except SpecError as exc:  # a bad override is the study file's fault: say so
            raise SpecError.from_issues([
                SpecIssue(file, lines.nearest(("specimens",)), "specimens",
                          f"with the study's specimens {spec.specimens!r}, the base spec "
                          f"{path} does not validate: {i.path}: {i.message}")
                for i in exc.issues]) from None
    sub = _sub_linemap(lines, ("base",))
    try:
        _check_plugin_names(spec.base, file, sub)
        return validate(build_run_model(), overridden(spec.base), file, sub), "<inline>"
    except SpecError as exc:  # name the fields as they are in the study file: base.<...>
        issues = [SpecIssue(i.file, i.line if i.line is not None else lines.nearest(("base",)),
                            "base" + ("." + i.path if i.path else ""), i.message)
                  for i in exc.issues]
        raise SpecError.from_issues(issues) from None


def _design_table(design, file: str, lines: LineMap, study_dir: Path = Path(".")
                  ) -> pd.DataFrame:
    """The design points as physical values, one column per factor."""
    from rocklab.study import design as doe

    if design.kind == "table":
        return _csv_design(design, file, lines, study_dir)
    loc = ("design", "factors")
    for name, values in design.factors.items():
        vals = list(values)
        if not all(math.isfinite(v) for v in vals):
            _fail(file, lines, loc + (name,), f"factor {name!r}: levels must be finite numbers")
        if design.kind != "latin_hypercube":
            if len(vals) < 1:
                _fail(file, lines, loc + (name,), f"factor {name!r} has no levels")
            if len(set(vals)) != len(vals):
                _fail(file, lines, loc + (name,), f"factor {name!r} repeats a level: {vals}")
        elif not vals[0] < vals[1]:
            _fail(file, lines, loc + (name,),
                  f"factor {name!r}: bounds must be [low, high] with low < high (got {vals})")

    if design.kind == "full_factorial":
        codes = doe.full_factorial([len(v) for v in design.factors.values()])
        return doe.apply_levels(codes, design.factors)

    if design.kind == "latin_hypercube":
        return doe.latin_hypercube(design.n, {k: tuple(v) for k, v in design.factors.items()},
                                   seed=design.seed).reset_index(drop=True)

    # orthogonal array
    try:
        codes = doe.orthogonal_array(design.array)
    except ValueError as exc:
        _fail(file, lines, ("design", "array"), str(exc))
    label = design.array
    names = list(design.factors)
    if design.rows == "paper_table5":
        table = pd.read_csv(doe.PAPER_TABLE5_CSV)
        cols = list(doe.PAPER_FACTORS)
        paper = doe.level_codes(table[cols])
        if paper.shape != codes.shape:
            _fail(file, lines, ("design", "rows"),
                  f"the paper's Table 5 is an L32(4^9) ({paper.shape[0]} runs x "
                  f"{paper.shape[1]} columns); it does not fit array {label!r} "
                  f"({codes.shape[0]} x {codes.shape[1]})")
        unknown = [n for n in names if n not in cols]
        if unknown:
            _fail(file, lines, loc + (unknown[0],),
                  f"with rows: paper_table5 factors are matched by name to the columns of "
                  f"Table 5; {unknown[0]!r} is not one of {', '.join(cols)}")
        codes = paper[:, [cols.index(n) for n in names]]
        label = "the paper's Table 5"
    if len(names) > codes.shape[1]:
        _fail(file, lines, loc, f"{len(names)} factors but {label} has only "
                                f"{codes.shape[1]} columns")
    for j, name in enumerate(names):
        r = int(codes[:, j].max()) + 1
        n_lev = len(design.factors[name])
        if n_lev != r:
            col = (f"column {j + 1} of {label}" if design.rows == "pydoe3"
                   else f"its column in {label}")
            _fail(file, lines, loc + (name,),
                  f"factor {name!r} has {n_lev} levels but {col} has {r}")
    return doe.apply_levels(codes[:, :len(names)], design.factors)


def _csv_design(design: TableDesign, file: str, lines: LineMap, study_dir: Path) -> pd.DataFrame:
    """The points of a ``table`` design, checked: the file reads, the factors are its columns,
    every value is a finite number, and there is at least one point."""
    path = study_dir / design.csv  # an absolute csv stays as written
    try:
        with open(path, newline="") as fh:  # pandas would rename a repeated column silently
            header = [c.strip() for c in next(csv.reader(fh), [])]
        table = pd.read_csv(path, dtype=str)  # as written, for the messages
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        _fail(file, lines, ("design", "csv"), f"cannot read {design.csv!r} ({path}): {exc}")
    repeated = sorted({c for c in header if header.count(c) > 1})
    if repeated:
        _fail(file, lines, ("design", "csv"),
              f"{design.csv!r}: column {repeated[0]!r} appears more than once")
    if len(table) == 0:
        _fail(file, lines, ("design", "csv"), f"{design.csv!r} holds no design points")
    names = list(design.factors or table.columns)
    for k, name in enumerate(names):
        if name not in table.columns:
            _fail(file, lines, ("design", "factors", k),
                  f"{name!r} is not a column of {design.csv!r}; columns: "
                  f"{', '.join(map(str, table.columns))}")
        col = pd.to_numeric(table[name], errors="coerce")
        bad = ~np.isfinite(col.to_numpy(float))
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            _fail(file, lines, ("design", "csv"),
                  f"{design.csv!r} row {row + 2}, column {name!r}: {table[name].iloc[row]!r} is "
                  f"not a finite number")
    return table[names].astype(float).reset_index(drop=True)  # every cell checked above


#: genesis fields of every specimen a factor may set, as ``specimens.<field>`` in ``mapping``
SPECIMEN_TARGETS = ("porosity", "installation_stress_mpa", "installation_gap_ratio",
                    "packing_emod_gpa")
SPECIMEN_PREFIX = "specimens."


def _material_fields(base) -> tuple[str, set[str]]:
    model = base.material.model
    params = plugins.contact_models.get(model).Params
    return model, {n for n in params.model_fields if n != "model"}


def _plain_number(x: Any) -> Any:
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating):
        return float(x)
    return x


def resolve_study(spec: StudySpec, file: str = "<inline>", lines: LineMap | None = None,
                  study_dir: str | Path = ".") -> ResolvedStudy:
    """Check a study against its base spec and build the plan of runs.

    Raises
    ------
    SpecError
        Naming ``file``, the line and the field of the first problem: base spec missing or
        invalid, levels that do not fit the array, a factor mapped to an unknown material
        parameter (or not mapped at all), a response no test of the base spec produces, a
        design point whose run spec does not validate (e.g. a negative modulus), bad seeds.
    """
    from rocklab.spec.models import build_run_model

    lines = lines or LineMap()
    base_model, base_source = _load_base(spec, file, lines, Path(study_dir))
    base = base_model.model_dump(mode="json")
    measured = base.get("measured") or {}
    if measured.get("dataset") and base_source != "<inline>" and \
            not Path(measured["dataset"]).is_absolute():
        # relative to the base spec file: keep it valid in the study folder's inlined copy
        measured["dataset"] = str((Path(base_source).parent / measured["dataset"]).resolve())

    # responses: known and produced by a test of the base spec
    tests_in_base = [t.test for t in base_model.tests]
    seen = set()
    for k, r in enumerate(spec.responses):
        if r in seen:
            _fail(file, lines, ("responses", k), f"response {r!r} is listed twice")
        seen.add(r)
        if r not in RESPONSES:
            _fail(file, lines, ("responses", k),
                  f"unknown response {r!r}; available: {', '.join(RESPONSES)}")
        needed = RESPONSES[r]
        if not any(t in tests_in_base for t in needed):
            _fail(file, lines, ("responses", k),
                  f"response {r!r} needs a {' or '.join(needed)} test, but the base spec "
                  f"({base_source}) has only: {', '.join(tests_in_base)}")

    design = _design_table(spec.design, file, lines, Path(study_dir))

    # mapping: design factor -> material parameter
    model, fields = _material_fields(base_model)
    for f in spec.mapping:
        if f not in design.columns:
            _fail(file, lines, ("mapping", f),
                  f"{f!r} is not a factor of the design; factors: {', '.join(design.columns)}")
    mapping: dict[str, str] = {}
    targets: dict[str, str] = {}
    specimen_targets = {SPECIMEN_PREFIX + n for n in SPECIMEN_TARGETS}
    for f in design.columns:
        target = spec.mapping.get(f, f if f in fields else None)
        where = ("mapping", f) if f in spec.mapping else ("design", "factors", f)
        if target is not None and target.startswith(SPECIMEN_PREFIX):
            if target not in specimen_targets:
                _fail(file, lines, where,
                      f"factor {f!r} is mapped to {target!r}; a specimen target is one of "
                      f"{', '.join(sorted(specimen_targets))}")
        elif target is None:
            _fail(file, lines, where,
                  f"factor {f!r} is not mapped to a material parameter; add it to 'mapping' "
                  f"(parameters of {model!r}: {', '.join(sorted(fields))})")
        elif target not in fields:
            _fail(file, lines, where,
                  f"factor {f!r} is mapped to {target!r}, which is not a parameter of the "
                  f"{model!r} material; available: {', '.join(sorted(fields))}")
        if target in targets:
            _fail(file, lines, where, f"factors {targets[target]!r} and {f!r} both set "
                                      f"material parameter {target!r}")
        targets[target] = f
        mapping[f] = target

    # replicates: packing seeds
    rep = spec.replicates
    if rep.seeds is not None:
        if len(rep.seeds) != rep.count:
            _fail(file, lines, ("replicates", "seeds"),
                  f"{len(rep.seeds)} seeds for {rep.count} replicates")
        if len(set(rep.seeds)) != len(rep.seeds) or min(rep.seeds) < 0:
            _fail(file, lines, ("replicates", "seeds"),
                  f"seeds must be distinct integers >= 0 (got {rep.seeds})")
        seeds = list(rep.seeds)
    else:
        first = next(iter(base["specimens"].values()), {}).get("seed", 1)
        seeds = [int(first) + r for r in range(rep.count)]

    # every run spec validates before anything runs
    run_model = build_run_model()
    runs: list[PlannedRun] = []
    for i, row in enumerate(design.itertuples(index=False)):
        values = {f: _plain_number(v) for f, v in zip(design.columns, row)}
        for r, seed in enumerate(seeds):
            run_id = run_id_of(i + 1, r + 1)
            d = copy.deepcopy(base)
            material = {mapping[f]: float(v) for f, v in values.items()
                        if not mapping[f].startswith(SPECIMEN_PREFIX)}
            d["material"].update(material)
            for s in d["specimens"].values():
                s["seed"] = int(seed)
                s.update({mapping[f][len(SPECIMEN_PREFIX):]: float(v) for f, v in values.items()
                          if mapping[f].startswith(SPECIMEN_PREFIX)})
            d["name"] = f"{base['name']}-{run_id}"
            try:
                run_model.model_validate(d)
            except ValidationError as exc:
                e = exc.errors()[0]
                loc = tuple(e.get("loc", ()))
                bad = [f for f, t in mapping.items() if t in loc]
                where = ("design", "factors", bad[0]) if bad else ("design",)
                _fail(file, lines, where,
                      f"design row {i + 1}: the run spec does not validate: "
                      f"{format_path(loc)}: {e.get('msg')} (got {e.get('input')!r})")
            runs.append(PlannedRun(run_id, i + 1, r + 1, int(seed), values, material, d))
    return ResolvedStudy(spec, base, design, mapping, seeds, runs, file, base_source)


def load_study(path: str | Path, settings=None) -> ResolvedStudy:
    """Load, validate and resolve a study file (see :func:`resolve_study`), with the
    ``FIELD.PATH=VALUE`` ``settings`` of :func:`apply_settings` applied first.

    Raises
    ------
    SpecError
        With the study file, line and field (or the base spec file for its own errors).
    """
    data, lines = load_yaml(path)
    data = apply_settings(data, settings or (), str(path))
    spec = validate(StudySpec, data, str(path), lines)
    return resolve_study(spec, str(path), lines, Path(path).parent)


def apply_settings(data: Any, settings, file: str) -> Any:
    """``data`` (a study file's mapping) with each ``FIELD.PATH=VALUE`` of ``settings`` set.

    VALUE is read as a YAML scalar (``servo``, ``0.3``, ``true``); the path is made of mapping
    keys (``specimens.genesis``). The result is validated like the file itself, and the
    resolved study (``study.yaml`` of the study folder) records it, so a resume sees it.

    Raises
    ------
    SpecError
        A setting without ``=``, an empty path, or a path through a value that is not a mapping.
    """
    from ruamel.yaml import YAML

    if not settings or not isinstance(data, dict):
        return data  # a file that is not a mapping fails validation, naming it
    data = copy.deepcopy(data)
    for item in settings:
        key, sep, raw = str(item).partition("=")
        parts = key.strip().split(".")
        if not sep or not all(parts):
            raise SpecError(file, None, "--set",
                            f"expected FIELD.PATH=VALUE, e.g. specimens.genesis=servo "
                            f"(got {item!r})")
        value = YAML(typ="safe").load(raw) if raw.strip() else None
        node = data
        for k, part in enumerate(parts[:-1]):
            nxt = node.setdefault(part, {})
            if not isinstance(nxt, dict):
                raise SpecError(file, None, "--set",
                                f"{'.'.join(parts[:k + 1])} is not a mapping (in {item!r})")
            node = nxt
        node[parts[-1]] = value
    return data
