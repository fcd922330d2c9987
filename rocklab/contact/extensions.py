"""Model extensions of the parallel bond as contact-model plugins (issue 6's remedies).

Each one is the PFC ``linearpbond`` material of :mod:`rocklab.contact.parallel_bond` with one
physical mechanism switched on, so a spec, a study or the discrepancy analysis selects it by
name (``model: pb_microcracks``) from the same registry as ``parallel_bond``. The parameters of
the mechanism are required (no silent default of "off"):

* ``pb_microcracks``: pre-existing open microcracks. A fraction ``crack_fraction`` of the
  bondable pairs stays unbonded with an initial aperture uniform in
  ``[0, crack_closure_strain (R1 + R2)]`` (a negative reference gap); they carry load once
  closed, which gives the concave-up toe of a rock's first loading (Walsh 1965; the
  ``crack_closure`` effect).
* ``pb_rolling``: grain interlock by rolling resistance, PFC's ``rrlinear`` law on the linear
  part: ``M_r <- M_r - k_r d(theta)``, ``k_r = k_s R_eff^2``, ``|M_r| <= mu_r R_eff F_n``
  (PFC manual, "Rolling Resistance Linear Model"; Iwashita & Oda 1998). It answers the
  ``strength_ratio`` and ``envelope_curvature`` effects.
* ``pb_weibull``: heterogeneity, bond strengths (tensile and cohesion alike) drawn per bond
  from a Weibull distribution of mean ``sigma_c_bar`` and coefficient of variation
  ``strength_cov`` (Potyondy & Cundall 2004 §3.1 used per-bond normal strengths); the
  ``strength_scatter`` effect.

Each mechanism is a sub-model of the parallel-bond law (:mod:`rocklab.contact.parallel_bond`:
the reference gap and ``rolling_moment`` of :mod:`rocklab.contact.linear` in ``interact``, the
strength draw and the microcrack apertures in the plugin's ``install``); these classes fix which
parameters are required.
"""
from __future__ import annotations

from typing import Literal

from pydantic import Field

from rocklab.contact.parallel_bond import ParallelBondModel, ParallelBondParams


class MicrocrackParams(ParallelBondParams):
    """Parallel bond with open microcracks (both crack parameters required, > 0)."""

    crack_fraction: float = Field(
        gt=0, lt=0.9, description="fraction of bondable pairs left as open microcracks [-]")
    crack_closure_strain: float = Field(
        gt=0, lt=0.05,
        description="largest microcrack aperture over R1+R2: apertures uniform in [0, this] [-]")


class RollingParams(ParallelBondParams):
    """Parallel bond with rolling resistance on the linear part (``mu_r`` required, > 0)."""

    rolling_friction: float = Field(
        gt=0, le=2.0, description="rolling-resistance coefficient mu_r [-]")


class WeibullParams(ParallelBondParams):
    """Parallel bond with Weibull-distributed bond strengths (spread required, > 0)."""

    strength_distribution: Literal["weibull"] = Field(
        "weibull", description="per-bond strength distribution (Weibull)")
    strength_cov: float = Field(
        gt=0, lt=1.0, description="coefficient of variation of bond strengths [-]")


class _Extension2D(ParallelBondModel):
    """The parallel bond's extensions: 2D only so far (no ``model3d``)."""

    model3d = None


class MicrocrackModel(_Extension2D):
    name = "pb_microcracks"
    Params = MicrocrackParams
    description = ("parallel bond + open microcracks (unbonded pairs with an initial aperture): "
                   "the closure toe of a first loading")
    conformance_params = {"crack_fraction": 0.1, "crack_closure_strain": 0.002}


class RollingModel(_Extension2D):
    name = "pb_rolling"
    Params = RollingParams
    description = ("parallel bond + PFC rrlinear rolling resistance on the linear part: grain "
                   "interlock (UCS/TS, friction angle, envelope)")
    conformance_params = {"rolling_friction": 0.3}


class WeibullModel(_Extension2D):
    name = "pb_weibull"
    Params = WeibullParams
    description = "parallel bond with Weibull-distributed bond strengths: heterogeneity"
    conformance_params = {"strength_cov": 0.3}


MICROCRACKS = MicrocrackModel()
ROLLING = RollingModel()
WEIBULL = WeibullModel()
