"""Measured lab data sets: a ``dataset.yaml`` manifest with CSV curves beside it.

The format is described in ``rocklab/data/dataset_format.md`` (shipped with the package). In
short::

    name: barun-dolomite            # [a-z0-9-]+
    rock: dolomite
    source: "Dang et al. 2021, Table 1"
    density_kg_m3: 2950             # optional
    properties: {ucs_mpa: 159.65, tensile_strength_mpa: 7.84, young_gpa: 24.16, poisson: 0.238,
                 friction_angle_deg: 53.77, cohesion_mpa: 21.52}   # any subset
    specimens:
      - {id: U1, test: ucs, length_mm: 80, width_mm: 40, curve: ucs_U1.csv, peak_stress_mpa: 158.2}
      - {id: T10a, test: triaxial, confining_mpa: 10, peak_stress_mpa: 251.0}
      - {id: B1, test: brazilian, diameter_mm: 40, thickness_mm: 20, peak_load_kn: 9.85}

Units are fixed and written into the names. Stress and axial strain are positive in
compression; lateral strain is negative when the specimen expands. A curve file has a header
row (``axial_strain,axial_stress_mpa[,lateral_strain]``) and rows in loading order; its peak is
the largest ``axial_stress_mpa``; post-peak rows may follow.

Loading is strict. Unknown keys and unknown curve columns are errors; so are a missing file, a
non-numeric or empty cell, a negative size, a curve whose strain does not increase up to the
peak, and values that are implausible in the stated unit (``ucs_mpa: 1.5e8`` is a value in Pa,
``young_gpa: 24160`` one in MPa, ``poisson: 23.8`` a percentage). Every error is a
:class:`DatasetError` naming the file, the line or the row (``row N`` counts data rows from 1,
header excluded, and the file line is given beside it), the column or field path, and the value.

Replicates (several specimens of one test and confinement) are kept apart: their spread is data.
"""
from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath, PureWindowsPath
from typing import Annotated, Any, Callable, Mapping, Optional

import numpy as np
import pandas as pd
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationInfo,
    field_validator,
    model_validator,
)

from rocklab.spec.loader import SpecError, dump_yaml, load_yaml, validate

__all__ = [
    "DATASET_FILE",
    "PLACEHOLDER",
    "CURVE_COLUMNS",
    "REQUIRED_CURVE_COLUMNS",
    "PEAK_TOLERANCE",
    "DatasetError",
    "Curve",
    "MeasuredProperties",
    "MeasuredSpecimen",
    "LabDataset",
    "brazilian_tensile_strength_mpa",
    "load_dataset",
    "read_curve",
    "write_curve",
    "write_dataset",
]

DATASET_FILE = "dataset.yaml"
"""File name of the manifest inside a data-set folder."""

PLACEHOLDER = "FILL_ME"
"""The value ``rocklab init`` writes where the user's own measurement goes (in the manifest
and the curve template); loading names every one still left."""

REQUIRED_CURVE_COLUMNS = ("axial_strain", "axial_stress_mpa")
"""Columns every curve file has."""

CURVE_COLUMNS = REQUIRED_CURVE_COLUMNS + ("lateral_strain",)
"""All columns a curve file may have, in the order they are written."""

PEAK_TOLERANCE = 0.10
"""Largest relative disagreement allowed between two records of one quantity (a stated
``peak_stress_mpa`` and its curve's peak; a stated ``tensile_strength_mpa`` and the one computed
from ``peak_load_kn``). Beyond it the data set is inconsistent (units, or the wrong file)."""

ROW_CONVENTION = "1-based data row, header excluded"


class DatasetError(ValueError):
    """A data set that cannot be read or is inconsistent.

    The message names the file and, where they apply, the line or row, the column or field path
    and the offending value. The same facts are available as attributes.

    Parameters
    ----------
    message : str
        The full message.
    file : str, optional
        The file concerned (manifest or curve).
    line : int, optional
        1-based line in that file.
    row : int, optional
        1-based data row of a curve file (the header is not counted).
    column : str, optional
        Curve column.
    field : str, optional
        Field path in the manifest, such as ``specimens[2].length_mm``.
    value : object, optional
        The offending value.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        row: int | None = None,
        column: str | None = None,
        field: str | None = None,
        value: Any = None,
    ):
        super().__init__(message)
        self.file = file
        self.line = line
        self.row = row
        self.column = column
        self.field = field
        self.value = value

    @classmethod
    def from_spec_error(cls, err: SpecError) -> "DatasetError":
        """Wrap a :class:`~rocklab.spec.loader.SpecError` (all its issues are kept)."""
        first = err.issues[0]
        return cls(str(err), file=first.file, line=first.line, field=first.path or None, value=first.value)


# --------------------------------------------------------------------------------------------
# plausibility of values in their stated units
# --------------------------------------------------------------------------------------------
def _g(x: float) -> str:
    """Compact number formatting for messages."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return f"{x:.6g}"


@dataclass(frozen=True)
class _Bounds:
    """Plausible range of a quantity in its unit, and the unit mistakes worth naming."""

    unit: str
    lo: float
    hi: float
    lo_open: bool = True
    hi_open: bool = False
    sign: str = ""  # "positive" or "nonnegative": violations read as "must be > 0" / ">= 0"
    alternatives: tuple[tuple[str, float], ...] = ()  # (unit the value may really be in, factor)
    typical: tuple[float, float] = (0.0, math.inf)  # where a rescaled value counts as a match

    def range_text(self, name: str) -> str:
        lo = "<" if self.lo_open else "<="
        hi = "<" if self.hi_open else "<="
        return f"{_g(self.lo)} {lo} {name} {hi} {_g(self.hi)}"

    def problem(self, name: str, value: float) -> str | None:
        """Why ``value`` is implausible, or None when it is fine."""
        if self.sign == "positive" and value <= 0:
            return "must be > 0"
        if self.sign == "nonnegative" and value < 0:
            return "must be >= 0"
        low_ok = value > self.lo if self.lo_open else value >= self.lo
        high_ok = value < self.hi if self.hi_open else value <= self.hi
        if low_ok and high_ok:
            return None
        unit = f" in {self.unit}" if self.unit else ""
        msg = f"implausible{unit}: expected {self.range_text(name)}"
        hints = []
        for alt, factor in self.alternatives:
            scaled = value * factor
            if self.typical[0] <= abs(scaled) <= self.typical[1]:
                shown = f"{_g(scaled)} {self.unit}".rstrip()
                hints.append(f"{alt} (= {shown})")
        if hints:
            msg += "; it looks like a value in " + " or ".join(hints) + ": inconsistent units"
        return msg


_STRESS_ALTS = (("Pa", 1e-6), ("kPa", 1e-3))
_STRAIN_ALTS = (("percent", 1e-2), ("microstrain", 1e-6))

BOUNDS: dict[str, _Bounds] = {
    "ucs_mpa": _Bounds("MPa", 0, 1000, sign="positive", alternatives=_STRESS_ALTS, typical=(1, 1000)),
    "tensile_strength_mpa": _Bounds("MPa", 0, 200, sign="positive", alternatives=_STRESS_ALTS, typical=(0.1, 200)),
    "young_gpa": _Bounds(
        "GPa", 0, 1000, sign="positive", alternatives=(("MPa", 1e-3), ("kPa", 1e-6), ("Pa", 1e-9)), typical=(0.1, 1000)
    ),
    "poisson": _Bounds("", 0, 0.5, hi_open=True, alternatives=(("percent", 1e-2),), typical=(0.01, 0.499)),
    "friction_angle_deg": _Bounds("deg", 0, 90, lo_open=False, hi_open=True, sign="nonnegative"),
    "cohesion_mpa": _Bounds(
        "MPa", 0, 1000, lo_open=False, sign="nonnegative", alternatives=_STRESS_ALTS, typical=(0.01, 1000)
    ),
    "density_kg_m3": _Bounds(
        "kg/m^3", 100, 25000, sign="positive", alternatives=(("g/cm^3", 1e3),), typical=(500, 10000)
    ),
    "size_mm": _Bounds(
        "mm", 1, 10000, lo_open=False, sign="positive", alternatives=(("m", 1e3), ("cm", 10)), typical=(5, 2000)
    ),
    "confining_mpa": _Bounds(
        "MPa", 0, 1000, lo_open=False, sign="nonnegative", alternatives=_STRESS_ALTS, typical=(0.1, 1000)
    ),
    "peak_stress_mpa": _Bounds("MPa", 0, 5000, sign="positive", alternatives=_STRESS_ALTS, typical=(1, 5000)),
    "peak_load_kn": _Bounds("kN", 0, 10000, sign="positive", alternatives=(("N", 1e-3),), typical=(0.01, 10000)),
    # curves: checked on the largest magnitude of the column
    "axial_strain": _Bounds("", 0, 0.2, lo_open=False, alternatives=_STRAIN_ALTS, typical=(1e-4, 0.2)),
    "lateral_strain": _Bounds("", 0, 0.2, lo_open=False, alternatives=_STRAIN_ALTS, typical=(1e-5, 0.2)),
    "axial_stress_mpa": _Bounds("MPa", 0, 5000, lo_open=False, alternatives=_STRESS_ALTS, typical=(1, 5000)),
}
"""Plausible ranges per quantity; outside them a value is an error (most often a unit slip)."""


def _number(value: Any) -> Any:
    """Refuse booleans, strings and non-finite numbers where a number is expected."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError("must be a number")
    if not math.isfinite(float(value)):
        raise ValueError("must be a finite number")
    return float(value)


def _plausible(kind: str, name: str | None = None) -> Callable[[float], float]:
    bounds = BOUNDS[kind]

    def check(value: float) -> float:
        problem = bounds.problem(name or kind, value)
        if problem:
            raise ValueError(problem)
        return value

    return check


def _quantity(kind: str, name: str | None = None) -> Any:
    return Annotated[float, BeforeValidator(_number), AfterValidator(_plausible(kind, name))]


def _id(value: Any) -> Any:
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value)
    return value


def _curve_path(value: str) -> str:
    if not value.strip():
        raise ValueError("must be a file name")
    if PurePosixPath(value).is_absolute() or PureWindowsPath(value).is_absolute():
        raise ValueError("must be a path relative to the manifest")
    if ".." in PurePosixPath(value.replace("\\", "/")).parts:
        raise ValueError("must stay inside the data set's folder (no '..')")
    return value


def brazilian_tensile_strength_mpa(peak_load_kn: float, diameter_mm: float, thickness_mm: float) -> float:
    """Brazilian (splitting) tensile strength, eq. 4 of Dang et al. (2021).

    ``TS = 2 P / (pi D t)``, evaluated in SI: ``P`` in N, ``D`` and ``t`` in m, giving Pa, then
    reported in MPa.

    Parameters
    ----------
    peak_load_kn : float
        Failure load P [kN].
    diameter_mm : float
        Disc diameter D [mm].
    thickness_mm : float
        Disc thickness t (the paper's H) [mm].

    Returns
    -------
    float
        Tensile strength [MPa].

    Examples
    --------
    >>> round(brazilian_tensile_strength_mpa(9.85, 40.0, 20.0), 2)
    7.84
    """
    load_n = peak_load_kn * 1e3
    diameter_m = diameter_mm * 1e-3
    thickness_m = thickness_mm * 1e-3
    ts_pa = 2.0 * load_n / (math.pi * diameter_m * thickness_m)
    return ts_pa * 1e-6


def _disagree(a: float, b: float) -> bool:
    return abs(a - b) > PEAK_TOLERANCE * max(abs(a), abs(b))


# --------------------------------------------------------------------------------------------
# models
# --------------------------------------------------------------------------------------------
#: the six summary properties, under the format's keys (the one list: run summaries,
#: calibration targets and the diagnosis use it)
PROPERTY_KEYS = ("ucs_mpa", "tensile_strength_mpa", "young_gpa", "poisson",
                 "friction_angle_deg", "cohesion_mpa")


class MeasuredProperties(BaseModel):
    """Summary properties of the rock; any subset may be given.

    Attributes
    ----------
    ucs_mpa : float, optional
        Uniaxial compressive strength [MPa].
    tensile_strength_mpa : float, optional
        Tensile strength [MPa].
    young_gpa : float, optional
        Young's modulus [GPa].
    poisson : float, optional
        Poisson's ratio [-], in (0, 0.5).
    friction_angle_deg : float, optional
        Internal friction angle [deg].
    cohesion_mpa : float, optional
        Cohesion [MPa].
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    ucs_mpa: Optional[_quantity("ucs_mpa")] = None
    tensile_strength_mpa: Optional[_quantity("tensile_strength_mpa")] = None
    young_gpa: Optional[_quantity("young_gpa")] = None
    poisson: Optional[_quantity("poisson")] = None
    friction_angle_deg: Optional[_quantity("friction_angle_deg")] = None
    cohesion_mpa: Optional[_quantity("cohesion_mpa")] = None

    def as_dict(self) -> dict[str, float]:
        """The properties that are given, by name (units in the names)."""
        return {k: v for k, v in self.model_dump().items() if v is not None}


class SpecimenSizes(BaseModel):
    """The sizes of the specimens a data set's values were measured on [mm], for a data set
    whose specimens are not listed one by one (summary values only). In 2D a cylindrical core
    of diameter D and length L is the rectangle D x L.

    Attributes
    ----------
    width_mm, length_mm : float, optional
        Width (core diameter) and length of the UCS and triaxial specimens [mm].
    diameter_mm : float, optional
        Diameter of the Brazilian disks [mm].
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    width_mm: Optional[_quantity("size_mm", "width_mm")] = None
    length_mm: Optional[_quantity("size_mm", "length_mm")] = None
    diameter_mm: Optional[_quantity("size_mm", "diameter_mm")] = None

    @model_validator(mode="after")
    def _rectangle_whole(self):
        if (self.width_mm is None) != (self.length_mm is None):
            raise ValueError("width_mm and length_mm go together (the UCS/triaxial rectangle)")
        return self


class MeasuredSpecimen(BaseModel):
    """One tested specimen.

    Attributes
    ----------
    id : str
        Identifier, unique in the data set (an integer in YAML is read as its string).
    test : str
        ``ucs``, ``brazilian``, ``triaxial`` or a test a plugin adds.
    length_mm, width_mm, diameter_mm, thickness_mm : float, optional
        Specimen size [mm], where known.
    confining_mpa : float, optional
        Confining pressure sigma3 [MPa]; required for ``triaxial``, absent or 0 for ``ucs``.
    curve : str, optional
        Curve file, relative to the manifest.
    peak_stress_mpa : float, optional
        Peak axial stress sigma1 [MPa] (not the deviator); optional when a curve is given.
    peak_load_kn : float, optional
        Failure load of a Brazilian test [kN]; needs ``diameter_mm`` and ``thickness_mm``.
    tensile_strength_mpa : float, optional
        Tensile strength given directly [MPa].
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: Annotated[str, BeforeValidator(_id), Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.\-]*$")]
    test: Annotated[str, Field(pattern=r"^[a-z][a-z0-9_]*$")]
    length_mm: Optional[_quantity("size_mm", "length_mm")] = None
    width_mm: Optional[_quantity("size_mm", "width_mm")] = None
    diameter_mm: Optional[_quantity("size_mm", "diameter_mm")] = None
    thickness_mm: Optional[_quantity("size_mm", "thickness_mm")] = None
    confining_mpa: Optional[_quantity("confining_mpa")] = Field(default=None, validate_default=True)
    curve: Optional[Annotated[str, AfterValidator(_curve_path)]] = None
    peak_stress_mpa: Optional[_quantity("peak_stress_mpa")] = None
    peak_load_kn: Optional[_quantity("peak_load_kn")] = None
    tensile_strength_mpa: Optional[_quantity("tensile_strength_mpa")] = None

    @field_validator("confining_mpa")
    @classmethod
    def _confinement_fits_test(cls, value: float | None, info: ValidationInfo) -> float | None:
        test = info.data.get("test")
        if test == "triaxial" and value is None:
            raise ValueError("required for a triaxial test (the confining pressure sigma3 in MPa)")
        if test == "ucs" and value not in (None, 0.0):
            raise ValueError("a ucs test is unconfined; use test: triaxial for a confined test")
        return value

    @field_validator("peak_stress_mpa")
    @classmethod
    def _sigma1_above_sigma3(cls, value: float | None, info: ValidationInfo) -> float | None:
        sigma3 = info.data.get("confining_mpa")
        if value is not None and sigma3 is not None and value <= sigma3:
            raise ValueError(
                f"the peak axial stress sigma1 must exceed confining_mpa ({_g(sigma3)} MPa)"
            )
        return value

    @field_validator("peak_load_kn")
    @classmethod
    def _load_gives_tensile_strength(cls, value: float | None, info: ValidationInfo) -> float | None:
        if value is None or info.data.get("test") != "brazilian":
            return value
        sizes = ("diameter_mm", "thickness_mm")
        if any(k not in info.data for k in sizes):
            return value  # a size failed its own validation; that error is reported
        missing = [k for k in sizes if info.data[k] is None]
        if missing:
            raise ValueError(
                "a Brazilian peak_load_kn needs diameter_mm and thickness_mm to give the tensile "
                f"strength 2P/(pi D t); missing: {', '.join(missing)}"
            )
        ts = brazilian_tensile_strength_mpa(value, info.data["diameter_mm"], info.data["thickness_mm"])
        bounds = BOUNDS["tensile_strength_mpa"]
        if bounds.problem("tensile_strength_mpa", ts):
            hint = ""
            if bounds.typical[0] <= ts * 1e-3 <= bounds.typical[1]:
                hint = f"; is the load in N (that would give {_g(ts * 1e-3)} MPa)? inconsistent units"
            raise ValueError(
                f"gives a tensile strength 2P/(pi D t) = {_g(ts)} MPa with diameter_mm="
                f"{_g(info.data['diameter_mm'])} and thickness_mm={_g(info.data['thickness_mm'])}, "
                f"outside {bounds.range_text('tensile_strength_mpa')}{hint}"
            )
        return value

    @field_validator("tensile_strength_mpa")
    @classmethod
    def _two_records_agree(cls, value: float | None, info: ValidationInfo) -> float | None:
        load, d, t = (info.data.get(k) for k in ("peak_load_kn", "diameter_mm", "thickness_mm"))
        if value is not None and None not in (load, d, t):
            ts = brazilian_tensile_strength_mpa(load, d, t)
            if _disagree(value, ts):
                raise ValueError(
                    f"disagrees with the {_g(ts)} MPa computed from peak_load_kn by 2P/(pi D t) "
                    f"(more than {PEAK_TOLERANCE:.0%} apart)"
                )
        return value

    @property
    def sigma3_mpa(self) -> float:
        """Confinement [MPa]; 0 when none is given."""
        return float(self.confining_mpa or 0.0)


class LabDataset(BaseModel):
    """A measured data set: summary properties and individual specimens.

    Load one with :func:`load_dataset`; write one with :func:`write_dataset`. Curves of a loaded
    data set are read (and checked) at load time and available through :meth:`curve`.

    Attributes
    ----------
    name : str
        Short id, ``[a-z0-9-]+``.
    rock : str
        Rock name.
    source : str
        Where the data come from.
    density_kg_m3 : float, optional
        Bulk density [kg/m^3].
    properties : MeasuredProperties
        Summary values.
    specimens : list of MeasuredSpecimen
        Individual tests, in file order.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: Annotated[str, Field(pattern=r"^[a-z0-9-]+$")]
    rock: Annotated[str, Field(min_length=1)]
    source: Annotated[str, Field(min_length=1)]
    density_kg_m3: Optional[_quantity("density_kg_m3")] = None
    properties: MeasuredProperties = Field(default_factory=MeasuredProperties)
    specimen_sizes: Optional[SpecimenSizes] = None
    specimens: list[MeasuredSpecimen] = Field(default_factory=list)

    _manifest: Optional[Path] = PrivateAttr(default=None)
    _curves: dict[str, "Curve"] = PrivateAttr(default_factory=dict)

    @field_validator("specimens")
    @classmethod
    def _unique(cls, specimens: list[MeasuredSpecimen]) -> list[MeasuredSpecimen]:
        seen: dict[str, int] = {}
        files: dict[str, int] = {}
        for i, s in enumerate(specimens):
            if s.id in seen:
                raise ValueError(f"duplicate specimen id {s.id!r} (specimens[{seen[s.id]}] and specimens[{i}])")
            seen[s.id] = i
            if s.curve is not None:
                key = PurePosixPath(s.curve.replace("\\", "/")).as_posix()
                if key in files:
                    raise ValueError(
                        f"curve file {s.curve!r} is used by specimens[{files[key]}] and specimens[{i}]"
                    )
                files[key] = i
        return specimens

    def __eq__(self, other: object) -> bool:
        """Equal content (fields only; where the data set was loaded from does not count)."""
        if not isinstance(other, LabDataset):
            return NotImplemented
        return self.__dict__ == other.__dict__

    __hash__ = None  # type: ignore[assignment]

    # ---- where it lives ---------------------------------------------------------------------
    @property
    def manifest_path(self) -> Path | None:
        """The ``dataset.yaml`` this data set was loaded from, if any."""
        return self._manifest

    @property
    def root(self) -> Path | None:
        """The folder of the manifest (curve paths are relative to it), if loaded."""
        return None if self._manifest is None else self._manifest.parent

    # ---- specimens and curves ---------------------------------------------------------------
    def geometry_mm(self) -> dict[str, float] | None:
        """The specimen sizes the data set was measured at [mm]: ``rect_width_mm``,
        ``rect_length_mm`` and ``disk_diameter_mm``, or None when it states none.

        From ``specimen_sizes`` where given, else the median sizes of the listed ``ucs`` and
        ``triaxial`` specimens (width, length) and ``brazilian`` ones (diameter). Where only one
        shape is known the other follows the ISRM suggested methods: a Brazilian disk of the
        core's diameter (ISRM 1978), a UCS specimen of length 2.5 diameters (ISRM 1979, L/D
        2.5-3.0).
        """
        sizes = self.specimen_sizes
        width = sizes.width_mm if sizes else None
        length = sizes.length_mm if sizes else None
        diameter = sizes.diameter_mm if sizes else None
        rects = [s for s in self.specimens if s.test in ("ucs", "triaxial")
                 and s.width_mm is not None and s.length_mm is not None]
        disks = [s.diameter_mm for s in self.specimens
                 if s.test == "brazilian" and s.diameter_mm is not None]
        if width is None and rects:
            width = float(np.median([s.width_mm for s in rects]))
            length = float(np.median([s.length_mm for s in rects]))
        if diameter is None and disks:
            diameter = float(np.median(disks))
        if width is None and diameter is None:
            return None
        if diameter is None:
            diameter = width
        if width is None:
            width, length = diameter, 2.5 * diameter
        return {"rect_width_mm": float(width), "rect_length_mm": float(length),
                "disk_diameter_mm": float(diameter)}

    def specimen(self, specimen_id: str) -> MeasuredSpecimen:
        """The specimen with this id.

        Raises
        ------
        KeyError
            No such specimen.
        """
        for s in self.specimens:
            if s.id == specimen_id:
                return s
        raise KeyError(f"data set {self.name!r} has no specimen {specimen_id!r}")

    def curve(self, specimen: MeasuredSpecimen | str) -> "Curve":
        """The stress-strain curve of a specimen.

        Parameters
        ----------
        specimen : MeasuredSpecimen or str
            The specimen or its id.

        Returns
        -------
        Curve
            The specimen's curve, read from its CSV file once and then kept.

        Raises
        ------
        DatasetError
            The specimen has no curve, or the data set was not loaded from a folder.
        """
        s = self.specimen(specimen) if isinstance(specimen, str) else specimen
        if s.curve is None:
            raise DatasetError(f"data set {self.name!r}: specimen {s.id!r} has no curve", field="curve")
        if s.id in self._curves:
            return self._curves[s.id]
        if self.root is None:
            raise DatasetError(
                f"data set {self.name!r}: the curve {s.curve!r} of specimen {s.id!r} is not loaded "
                "(the data set was not read from a folder)"
            )
        c = read_curve(self.root / s.curve)
        self._curves[s.id] = c
        return c

    def peak_stress_mpa(self, specimen: MeasuredSpecimen | str) -> float | None:
        """Peak axial stress sigma1 [MPa]: the stated value, else the curve's peak, else None."""
        s = self.specimen(specimen) if isinstance(specimen, str) else specimen
        if s.peak_stress_mpa is not None:
            return s.peak_stress_mpa
        if s.curve is not None:
            return self.curve(s).peak_stress_mpa
        return None

    def tensile_strength_mpa(self, specimen: MeasuredSpecimen | str) -> float | None:
        """Tensile strength [MPa]: from a Brazilian ``peak_load_kn`` by eq. 4, else the stated value."""
        s = self.specimen(specimen) if isinstance(specimen, str) else specimen
        if s.test == "brazilian" and None not in (s.peak_load_kn, s.diameter_mm, s.thickness_mm):
            return brazilian_tensile_strength_mpa(s.peak_load_kn, s.diameter_mm, s.thickness_mm)
        return s.tensile_strength_mpa

    # ---- grouped views ----------------------------------------------------------------------
    def replicate_groups(self) -> dict[tuple[str, float], list[MeasuredSpecimen]]:
        """Specimens grouped as replicates: same test and same confinement.

        Returns
        -------
        dict
            ``(test, confining_mpa)`` -> specimens in file order; a missing confinement counts as
            0.0. Groups are in order of first appearance.
        """
        groups: dict[tuple[str, float], list[MeasuredSpecimen]] = {}
        for s in self.specimens:
            groups.setdefault((s.test, s.sigma3_mpa), []).append(s)
        return groups

    def peaks_by_confinement(self) -> pd.DataFrame:
        """Peak strengths of the ``ucs`` and ``triaxial`` specimens, replicates kept apart.

        Returns
        -------
        pandas.DataFrame
            Columns ``sigma3_mpa`` (0 for ucs), ``sigma1_mpa`` (peak axial stress) and ``id``,
            sorted by ``sigma3_mpa`` (stable, so file order within a confinement). Specimens
            with neither a stated peak nor a curve are left out.
        """
        rows = []
        for s in self.specimens:
            if s.test not in ("ucs", "triaxial"):
                continue
            peak = self.peak_stress_mpa(s)
            if peak is not None:
                rows.append((s.sigma3_mpa, float(peak), s.id))
        df = pd.DataFrame(rows, columns=["sigma3_mpa", "sigma1_mpa", "id"])
        df = df.astype({"sigma3_mpa": float, "sigma1_mpa": float, "id": object})
        return df.sort_values("sigma3_mpa", kind="stable").reset_index(drop=True)

    def tensile_strengths_mpa(self) -> pd.Series:
        """Tensile strength of every specimen that has one.

        Brazilian specimens with ``peak_load_kn``, ``diameter_mm`` and ``thickness_mm`` use
        eq. 4, ``TS = 2P/(pi D t)`` evaluated in SI (:func:`brazilian_tensile_strength_mpa`);
        otherwise a stated ``tensile_strength_mpa`` is used.

        Returns
        -------
        pandas.Series
            Tensile strength [MPa], indexed by specimen id, named ``tensile_strength_mpa``.
        """
        values = {}
        for s in self.specimens:
            ts = self.tensile_strength_mpa(s)
            if ts is not None:
                values[s.id] = ts
        out = pd.Series(values, dtype=float, name="tensile_strength_mpa")
        out.index.name = "id"
        return out

    def property_values(self) -> dict[str, float]:
        """The summary properties that are given (``ucs_mpa``, ``young_gpa``, ...)."""
        return self.properties.as_dict()

    def to_summary(self) -> dict[str, Any]:
        """A plain, JSON-friendly summary: identity, properties and replicate statistics.

        Returns
        -------
        dict
            ``name``, ``rock``, ``source``, ``density_kg_m3``, ``properties`` (the given ones),
            ``n_specimens``, and ``groups``: one entry per replicate group with ``test``,
            ``confining_mpa``, ``n``, ``ids``, ``quantity`` (``peak_stress_mpa`` or
            ``tensile_strength_mpa``), ``n_values``, ``mean``, ``std`` (sample, ddof=1; None
            for fewer than two values), ``min`` and ``max``.
        """
        groups = []
        for (test, sigma3), members in self.replicate_groups().items():
            if test == "brazilian":
                quantity, get = "tensile_strength_mpa", self.tensile_strength_mpa
            else:
                quantity, get = "peak_stress_mpa", self.peak_stress_mpa
            vals = [v for v in (get(s) for s in members) if v is not None]
            if not vals and test not in ("ucs", "triaxial", "brazilian"):
                quantity = "tensile_strength_mpa"
                vals = [v for v in (self.tensile_strength_mpa(s) for s in members) if v is not None]
            arr = np.asarray(vals, dtype=float)
            groups.append(
                {
                    "test": test,
                    "confining_mpa": sigma3,
                    "n": len(members),
                    "ids": [s.id for s in members],
                    "quantity": quantity,
                    "n_values": int(arr.size),
                    "mean": float(arr.mean()) if arr.size else None,
                    "std": float(arr.std(ddof=1)) if arr.size > 1 else None,
                    "min": float(arr.min()) if arr.size else None,
                    "max": float(arr.max()) if arr.size else None,
                }
            )
        return {
            "name": self.name,
            "rock": self.rock,
            "source": self.source,
            "density_kg_m3": self.density_kg_m3,
            "properties": self.property_values(),
            "n_specimens": len(self.specimens),
            "groups": groups,
        }


# --------------------------------------------------------------------------------------------
# curves
# --------------------------------------------------------------------------------------------
def _row_text(row: int, line: int | None) -> str:
    if line is None:
        return f"row {row} ({ROW_CONVENTION})"
    return f"row {row} ({ROW_CONVENTION}; file line {line})"


@dataclass(frozen=True, eq=False)
class Curve:
    """A measured stress-strain curve, checked on construction.

    Parameters
    ----------
    axial_strain : array_like
        Axial strain [-], positive in compression.
    axial_stress_mpa : array_like
        Axial stress sigma1 [MPa], positive in compression.
    lateral_strain : array_like, optional
        Lateral strain [-], negative when the specimen expands.
    source : str, optional
        File the curve belongs to (named in errors).
    file_lines : sequence of int, optional
        File line of each row (for messages); by default rows are not tied to lines.

    Raises
    ------
    DatasetError
        Unequal lengths, fewer than two rows, a non-finite value, strain not increasing up to
        the peak, a non-positive peak, or values implausible in the stated units.

    Notes
    -----
    Arrays are stored read-only as float64. The peak is the first row of largest
    ``axial_stress_mpa``.
    """

    axial_strain: np.ndarray
    axial_stress_mpa: np.ndarray
    lateral_strain: Optional[np.ndarray] = None
    source: Optional[str] = None
    file_lines: Optional[tuple[int, ...]] = field(default=None, repr=False)

    def __post_init__(self) -> None:
        cols = {"axial_strain": self.axial_strain, "axial_stress_mpa": self.axial_stress_mpa}
        if self.lateral_strain is not None:
            cols["lateral_strain"] = self.lateral_strain
        file = self.source or "<curve>"
        arrays = {}
        for name, values in cols.items():
            arr = np.array(values, dtype=float, copy=True).reshape(-1)
            arr.flags.writeable = False
            arrays[name] = arr
        n = {k: v.size for k, v in arrays.items()}
        if len(set(n.values())) != 1:
            raise DatasetError(f"{file}: columns have different lengths {n}", file=self.source)
        object.__setattr__(self, "axial_strain", arrays["axial_strain"])
        object.__setattr__(self, "axial_stress_mpa", arrays["axial_stress_mpa"])
        object.__setattr__(self, "lateral_strain", arrays.get("lateral_strain"))
        if self.file_lines is not None:
            object.__setattr__(self, "file_lines", tuple(int(x) for x in self.file_lines))
        self._check(arrays)

    # ---- checks -----------------------------------------------------------------------------
    def _where(self, i: int) -> str:
        line = self.file_lines[i] if self.file_lines is not None and i < len(self.file_lines) else None
        return _row_text(i + 1, line)

    def _fail(self, i: int | None, column: str | None, message: str, value: Any = None) -> DatasetError:
        file = self.source or "<curve>"
        parts = [file]
        if i is not None:
            parts.append(self._where(i))
        if column is not None:
            parts.append(f"column {column!r}")
        line = self.file_lines[i] if (i is not None and self.file_lines is not None and i < len(self.file_lines)) else None
        return DatasetError(
            ": ".join([", ".join(parts), message]),
            file=self.source,
            line=line,
            row=None if i is None else i + 1,
            column=column,
            value=value,
        )

    def _check(self, arrays: Mapping[str, np.ndarray]) -> None:
        n = self.axial_strain.size
        if n < 2:
            raise self._fail(None, None, f"a curve needs at least 2 data rows, found {n}")
        for name, arr in arrays.items():
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                i = int(bad[0])
                raise self._fail(i, name, f"not a finite number (got {float(arr[i])!r})", float(arr[i]))
        peak = self.peak_index
        if self.axial_stress_mpa[peak] <= 0:
            raise self._fail(
                peak, "axial_stress_mpa",
                f"the peak stress must be > 0 (stress is positive in compression; got {float(self.axial_stress_mpa[peak])!r})",
                float(self.axial_stress_mpa[peak]),
            )
        strain = self.axial_strain
        steps = np.flatnonzero(np.diff(strain[: peak + 1]) <= 0)
        if steps.size:
            i = int(steps[0]) + 1
            raise self._fail(
                i, "axial_strain",
                f"strain must increase up to the peak (data row {peak + 1}); got {float(strain[i])!r} after "
                f"{float(strain[i - 1])!r} in the row before",
                float(strain[i]),
            )
        for name, arr in arrays.items():
            i = int(np.argmax(np.abs(arr)))
            value = float(abs(arr[i]))
            problem = BOUNDS[name].problem(f"|{name}|", value)
            if problem:
                raise self._fail(i, name, f"{problem} (got {float(arr[i])!r})", float(arr[i]))
        if self.lateral_strain is not None and self.lateral_strain[peak] > 0:
            raise self._fail(
                peak, "lateral_strain",
                f"positive at the peak (got {float(self.lateral_strain[peak])!r}); lateral strain is negative "
                "when the specimen expands (Poisson's ratio = -lateral_strain / axial_strain): "
                "inconsistent sign convention",
                float(self.lateral_strain[peak]),
            )

    # ---- derived ----------------------------------------------------------------------------
    def __len__(self) -> int:
        return int(self.axial_strain.size)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Curve):
            return NotImplemented
        if (self.lateral_strain is None) != (other.lateral_strain is None):
            return False
        same = np.array_equal(self.axial_strain, other.axial_strain) and np.array_equal(
            self.axial_stress_mpa, other.axial_stress_mpa
        )
        if self.lateral_strain is not None:
            same = same and np.array_equal(self.lateral_strain, other.lateral_strain)
        return bool(same)

    __hash__ = None  # type: ignore[assignment]

    @property
    def peak_index(self) -> int:
        """0-based index of the peak row (first row of largest ``axial_stress_mpa``)."""
        return int(np.argmax(self.axial_stress_mpa))

    @property
    def peak_stress_mpa(self) -> float:
        """Peak axial stress [MPa]."""
        return float(self.axial_stress_mpa[self.peak_index])

    @property
    def peak_axial_strain(self) -> float:
        """Axial strain at the peak [-]."""
        return float(self.axial_strain[self.peak_index])

    @property
    def columns(self) -> tuple[str, ...]:
        """The columns present, in file order."""
        return CURVE_COLUMNS if self.lateral_strain is not None else REQUIRED_CURVE_COLUMNS

    def to_frame(self) -> pd.DataFrame:
        """The curve as a DataFrame with the file's column names."""
        data = {"axial_strain": self.axial_strain, "axial_stress_mpa": self.axial_stress_mpa}
        if self.lateral_strain is not None:
            data["lateral_strain"] = self.lateral_strain
        return pd.DataFrame({k: np.array(v) for k, v in data.items()})

    @classmethod
    def from_frame(cls, frame: pd.DataFrame | Mapping[str, Any], source: str | None = None) -> "Curve":
        """Build a curve from a DataFrame (or a mapping of columns), checking every cell.

        Parameters
        ----------
        frame : pandas.DataFrame or mapping
            Columns ``axial_strain``, ``axial_stress_mpa`` and optionally ``lateral_strain``.
        source : str, optional
            File name used in errors.

        Returns
        -------
        Curve
            The checked curve (strains [-], stresses [MPa]).

        Raises
        ------
        DatasetError
            Unknown or missing columns, or a cell that is not a number (row numbers are 1-based
            positions in the frame).
        """
        file = source or "<curve>"
        df = frame if isinstance(frame, pd.DataFrame) else pd.DataFrame(dict(frame))
        names = [str(c) for c in df.columns]
        _check_columns(names, file, where="")
        cols: dict[str, np.ndarray] = {}
        for name in names:
            values = df[name].tolist()
            out = np.empty(len(values))
            for i, v in enumerate(values):
                try:
                    out[i] = _cell_number(v)
                except ValueError as exc:
                    raise DatasetError(
                        f"{file}, {_row_text(i + 1, None)}, column {name!r}: {exc} (got {v!r})",
                        file=source, row=i + 1, column=name, value=v,
                    ) from None
            cols[name] = out
        return cls(cols["axial_strain"], cols["axial_stress_mpa"], cols.get("lateral_strain"), source=source)


def _cell_number(v: Any) -> float:
    if isinstance(v, (bool, np.bool_)):
        raise ValueError("not a number")
    if isinstance(v, str):
        if not v.strip():
            raise ValueError("empty cell")
        if v.strip() == PLACEHOLDER:
            raise ValueError(f"still the placeholder {PLACEHOLDER} of `rocklab init`: put "
                             "your readings here")
        try:
            return float(v.strip())
        except ValueError:
            raise ValueError("not a number") from None
    if v is None:
        raise ValueError("empty cell")
    try:
        return float(v)
    except (TypeError, ValueError):
        raise ValueError("not a number") from None


def _check_columns(names: list[str], file: str, where: str) -> None:
    loc = f"{file}{where}"
    seen = set()
    for name in names:
        if name in seen:
            raise DatasetError(f"{loc}: column {name!r} appears twice", file=file, column=name, value=name)
        seen.add(name)
        if name not in CURVE_COLUMNS:
            raise DatasetError(
                f"{loc}: column {name!r}: unknown column; allowed: {', '.join(CURVE_COLUMNS)}",
                file=file, column=name, value=name,
            )
    for name in REQUIRED_CURVE_COLUMNS:
        if name not in seen:
            raise DatasetError(
                f"{loc}: missing required column {name!r} (found: {', '.join(names) or 'none'}; "
                f"required: {', '.join(REQUIRED_CURVE_COLUMNS)})",
                file=file, column=name,
            )


def read_curve(path: str | os.PathLike[str]) -> Curve:
    """Read and check a curve CSV file.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file: a header row, then one row per reading in loading order. Blank lines are
        skipped.

    Returns
    -------
    Curve

    Raises
    ------
    DatasetError
        Missing file, bad header, a row of the wrong length, a non-numeric or empty cell, or any
        check of :class:`Curve`. Rows are 1-based data rows (header excluded); the file line is
        given too.
    """
    file = str(path)
    p = Path(path)
    if not p.is_file():
        raise DatasetError(f"{file}: curve file not found", file=file)
    try:
        with p.open(newline="", encoding="utf-8-sig") as fh:
            reader = csv.reader(fh)
            header = None
            header_line = 0
            rows: list[list[str]] = []
            lines: list[int] = []
            for rec in reader:
                if not rec or all(not c.strip() for c in rec):
                    continue
                if header is None:
                    header = [c.strip() for c in rec]
                    header_line = reader.line_num
                    continue
                rows.append(rec)
                lines.append(reader.line_num)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise DatasetError(f"{file}: cannot read curve file: {exc}", file=file) from exc
    if header is None:
        raise DatasetError(f"{file}: empty file; expected a header row ({', '.join(CURVE_COLUMNS)})", file=file)
    _check_columns(header, file, where=f", line {header_line} (header)")
    cols = {name: np.empty(len(rows)) for name in header}
    for r, (rec, line) in enumerate(zip(rows, lines), start=1):
        if len(rec) != len(header):
            raise DatasetError(
                f"{file}, {_row_text(r, line)}: has {len(rec)} cells, the header has {len(header)}",
                file=file, line=line, row=r,
            )
        for name, cell in zip(header, rec):
            try:
                cols[name][r - 1] = _cell_number(cell)
            except ValueError as exc:
                raise DatasetError(
                    f"{file}, {_row_text(r, line)}, column {name!r}: {exc} (got {cell!r})",
                    file=file, line=line, row=r, column=name, value=cell,
                ) from None
    return Curve(
        cols["axial_strain"], cols["axial_stress_mpa"], cols.get("lateral_strain"), source=file, file_lines=lines
    )


def write_curve(curve: Curve, path: str | os.PathLike[str]) -> None:
    """Write a curve as CSV, with every float at full (round-trip) precision.

    Parameters
    ----------
    curve : Curve
        The curve.
    path : str or os.PathLike
        Target file (its folder must exist).
    """
    columns = curve.columns
    arrays = [getattr(curve, c) for c in columns]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(columns)
        for row in zip(*arrays):
            w.writerow([repr(float(v)) for v in row])


# --------------------------------------------------------------------------------------------
# loading and writing
# --------------------------------------------------------------------------------------------
def _manifest_of(path: str | os.PathLike[str]) -> Path:
    p = Path(path)
    if p.is_dir():
        return p / DATASET_FILE
    return p


def _check_against_curve(ds: LabDataset, i: int, s: MeasuredSpecimen, c: Curve, manifest: str, lines: Any) -> None:
    """Cross-checks between a specimen's fields and its curve."""

    def where(fieldname: str) -> tuple[str, int | None]:
        loc = ("specimens", i, fieldname)
        line = lines.nearest(loc) if lines is not None else None
        return (f"{manifest}:{line}" if line is not None else manifest), line

    peak_row = _row_text(c.peak_index + 1, c.file_lines[c.peak_index] if c.file_lines else None)
    if s.peak_stress_mpa is not None and _disagree(s.peak_stress_mpa, c.peak_stress_mpa):
        at, line = where("peak_stress_mpa")
        raise DatasetError(
            f"{at}: specimens[{i}].peak_stress_mpa: {s.peak_stress_mpa!r} MPa disagrees with the peak "
            f"{c.peak_stress_mpa!r} MPa of its curve {c.source} ({peak_row}) by more than "
            f"{PEAK_TOLERANCE:.0%}: inconsistent units or the wrong curve",
            file=manifest, line=line, field=f"specimens[{i}].peak_stress_mpa", value=s.peak_stress_mpa,
        )
    if s.confining_mpa is not None and c.peak_stress_mpa <= s.confining_mpa:
        raise DatasetError(
            f"{c.source}, {peak_row}, column 'axial_stress_mpa': the peak axial stress sigma1 "
            f"({c.peak_stress_mpa!r} MPa) must exceed confining_mpa ({_g(s.confining_mpa)} MPa) of "
            f"specimen {s.id!r}",
            file=c.source, row=c.peak_index + 1, column="axial_stress_mpa", value=c.peak_stress_mpa,
        )


def _with_context(err: DatasetError, context: str) -> DatasetError:
    new = DatasetError(
        f"{err} [{context}]", file=err.file, line=err.line, row=err.row, column=err.column,
        field=err.field, value=err.value,
    )
    return new


def _no_placeholders(data: Any, file: str, lines: Any) -> None:
    """A SpecError listing every :data:`PLACEHOLDER` still in a manifest (``rocklab init``'s
    template), each with its line and field."""
    from rocklab.spec.loader import SpecIssue, format_path

    found: list[tuple] = []

    def walk(node: Any, loc: tuple) -> None:
        if isinstance(node, dict):
            for k, v in node.items():
                walk(v, loc + (k,))
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, loc + (i,))
        elif isinstance(node, str) and PLACEHOLDER in node:
            found.append(loc)

    walk(data, ())
    if found:
        raise SpecError.from_issues([SpecIssue(
            file, lines.nearest(loc), format_path(loc),
            f"still the placeholder {PLACEHOLDER} of `rocklab init`: put your value here, or "
            "delete the line",
            loc=loc, value=PLACEHOLDER) for loc in found])


def load_dataset(path: str | os.PathLike[str]) -> LabDataset:
    """Load and check a measured data set.

    Parameters
    ----------
    path : str or os.PathLike
        The data-set folder or its ``dataset.yaml``.

    Returns
    -------
    LabDataset
        With every curve read and checked (see :meth:`LabDataset.curve`).

    Raises
    ------
    DatasetError
        Anything wrong with the manifest (``file:line: field.path: message (got value)``, all
        problems listed) or a curve (``file, row N (1-based data row, header excluded; file line
        M), column 'c': message (got value)``).
    """
    manifest = _manifest_of(path)
    mfile = str(manifest)
    if not manifest.is_file():
        hint = f" (a data set is a folder with a {DATASET_FILE} manifest)" if manifest.name == DATASET_FILE else ""
        raise DatasetError(f"{mfile}: file not found{hint}", file=mfile)
    try:
        data, lines = load_yaml(manifest)
        _no_placeholders(data, mfile, lines)
        ds = validate(LabDataset, data, mfile, lines)
    except SpecError as exc:
        raise DatasetError.from_spec_error(exc) from None
    root = manifest.parent
    curves: dict[str, Curve] = {}
    for i, s in enumerate(ds.specimens):
        if s.curve is None:
            continue
        line = lines.nearest(("specimens", i, "curve"))
        context = f"curve of specimen {s.id!r}, {mfile}:{line}: specimens[{i}].curve"
        target = (root / s.curve).resolve()
        if not target.is_relative_to(root.resolve()):
            raise DatasetError(f"{mfile}:{line}: specimens[{i}].curve: the file lies outside the "
                               f"data set's folder (a link?); it is not read (got {s.curve!r})",
                               file=mfile, line=line, field=f"specimens[{i}].curve", value=s.curve)
        try:
            c = read_curve(root / s.curve)
            _check_against_curve(ds, i, s, c, mfile, lines)
        except DatasetError as exc:
            if exc.file == mfile:
                raise
            raise _with_context(exc, context) from None
        curves[s.id] = c
    ds._manifest = manifest
    ds._curves = curves
    return ds


def _default_curve_name(s: MeasuredSpecimen) -> str:
    return f"{s.test}_{s.id}.csv"


def write_dataset(
    dataset: LabDataset,
    folder: str | os.PathLike[str],
    curves: Mapping[str, pd.DataFrame | Curve | Mapping[str, Any]] | None = None,
    *,
    overwrite: bool = False,
) -> LabDataset:
    """Write a data set (manifest and curve files) that :func:`load_dataset` reads back exactly.

    Parameters
    ----------
    dataset : LabDataset
        The data set.
    folder : str or os.PathLike
        Target folder; created if needed.
    curves : mapping, optional
        Curve per specimen id: a DataFrame (columns ``axial_strain``, ``axial_stress_mpa``
        and optionally ``lateral_strain``), a :class:`Curve` or a mapping of columns. A curve
        given for a specimen without a ``curve`` file name is written as ``{test}_{id}.csv``.
        Specimens that name a curve but are not in ``curves`` use the curve already loaded
        with ``dataset``.
    overwrite : bool, default False
        Replace existing files.

    Returns
    -------
    LabDataset
        The data set as loaded back from ``folder`` (equal to ``dataset`` except for curve file
        names filled in).

    Raises
    ------
    DatasetError
        A curve for an unknown specimen, a specimen naming a curve with no data, or a curve that
        fails the checks of :class:`Curve` (nothing is written then).
    FileExistsError
        A target file exists and ``overwrite`` is False.
    """
    curves = dict(curves or {})
    folder = Path(folder)
    ids = {s.id for s in dataset.specimens}
    unknown = sorted(set(curves) - ids)
    if unknown:
        raise DatasetError(f"data set {dataset.name!r}: curves given for unknown specimen id(s) {unknown}")
    manifest = folder / DATASET_FILE
    specimens = []
    for s in dataset.specimens:
        if s.id in curves and s.curve is None:
            s = s.model_copy(update={"curve": _default_curve_name(s)})
        specimens.append(s)
    out = LabDataset.model_validate(
        {**dataset.model_dump(exclude_none=True), "specimens": [s.model_dump(exclude_none=True) for s in specimens]}
    )
    prepared: dict[str, tuple[Path, Curve]] = {}
    for i, s in enumerate(out.specimens):
        if s.curve is None:
            continue
        target = folder / s.curve
        if s.id in curves:
            given = curves[s.id]
            c = given if isinstance(given, Curve) else Curve.from_frame(given, source=str(target))
        elif s.id in dataset._curves or dataset.root is not None:
            c = dataset.curve(s.id)
        else:
            raise DatasetError(
                f"data set {dataset.name!r}: specimens[{i}] ({s.id!r}) names curve {s.curve!r} but no "
                "curve data were given",
                field=f"specimens[{i}].curve", value=s.curve,
            )
        _check_against_curve(out, i, s, c, f"{manifest} (not yet written)", None)
        prepared[s.id] = (target, c)
    targets = [manifest] + [t for t, _ in prepared.values()]
    if not overwrite:
        for t in targets:
            if t.exists():
                raise FileExistsError(f"{t}: exists (pass overwrite=True to replace it)")
    folder.mkdir(parents=True, exist_ok=True)
    for target, c in prepared.values():
        target.parent.mkdir(parents=True, exist_ok=True)
        write_curve(c, target)
    text = "# rocklab measured data set; format: rocklab/data/dataset_format.md\n"
    text += dump_yaml(out.model_dump(mode="json", exclude_none=True))
    manifest.write_text(text, encoding="utf-8")
    return load_dataset(folder)
