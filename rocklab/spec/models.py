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

import hashlib
import json
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, create_model, model_validator

from rocklab import plugins
from rocklab.genesis.specimen import SpecimenSpec
from rocklab.spec.loader import SpecError, SpecIssue, load_yaml, validate


class RunOptions(BaseModel):
    """Numerical controls shared by every test of a run."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    damping: float = Field(0.7, ge=0, lt=1, description="Cundall local damping alpha [-]")
    timestep_safety: float = Field(0.8, gt=0, le=1, description="fraction of the critical step")
    fixed_timestep_s: float = Field(0.0, ge=0, description="fixed timestep, 0 = automatic [s]")
    seed: int = Field(1, ge=0, description="seed of per-bond strength draws")
    velocity_limit_m_s: float = Field(200.0, gt=0,
                                      description="particle speed treated as a blow-up [m/s]")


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
            for k, t in enumerate(self.tests):
                if t.specimen not in self.specimens:
                    raise ValueError(
                        f"tests[{k}].{t.test}.specimen: unknown specimen {t.specimen!r}; "
                        f"defined: {', '.join(self.specimens) or '(none)'}")
                shape = getattr(plugins.labtests.get(t.test), "shape", None)
                have = self.specimens[t.specimen].shape
                if shape and have != shape:
                    raise ValueError(
                        f"tests[{k}].{t.test}.specimen: the {t.test} test needs a {shape} "
                        f"specimen, {t.specimen!r} is a {have}")
            return self

    return create_model(
        "RunSpec",
        __base__=_Checks,
        __config__=ConfigDict(extra="forbid", frozen=True),
        schema_version=(Literal[1], 1),
        name=(str, Field(pattern=r"^[A-Za-z0-9_.-]+$")),
        description=(str, ""),
        specimens=(dict[str, SpecimenSpec], ...),
        material=(mat_union, ...),
        tests=(list[test_union], Field(min_length=1)),
        run=(RunOptions, RunOptions()),
        measured=(MeasuredRef | None, None),
    )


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


def load_run_spec(path: str | Path):
    """Load and validate a run spec file; raises :class:`SpecError` naming file, line, field."""
    data, linemap = load_yaml(path)
    _check_plugin_names(data, str(path), linemap)
    return validate(build_run_model(), data, str(path), linemap)


def spec_hash(spec: BaseModel) -> str:
    """SHA-256 of the resolved spec (defaults filled in), for provenance."""
    blob = json.dumps(spec.model_dump(mode="json"), sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()
