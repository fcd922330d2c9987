"""The simulated side of a diagnosis: the lab programme run once per packing seed.

:func:`simulate_seed` is the one place the diagnosis runs the engine, through the shared lab
programme (:mod:`rocklab.programme`, run by :func:`rocklab.runner.run_spec`);
:class:`SimulatedSet` holds its runs.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from rocklab.jsonio import plain

PLATEN_VELOCITY_M_S = 0.05
"""Platen velocity of every simulated test [m/s] (the calibration's default)."""

__all__ = ["PLATEN_VELOCITY_M_S", "simulate_seed", "SimulatedSet", "simulate", "tests_simulated", "sim_summary"]


def simulate_seed(params: dict, seed: int, fidelity: str, tests: tuple[str, ...],
                  confining: tuple[float, ...], velocity: float = PLATEN_VELOCITY_M_S,
                  model: str = "parallel_bond", genesis: dict | None = None) -> dict[str, Any]:
    """One packing seed of the lab programme (a :class:`rocklab.programme.Programme`'s run
    spec, run by :func:`rocklab.runner.run_spec` as every lab programme is); top level so
    process pools can pickle it. ``model`` is the contact model (registry name), ``genesis``
    the specimen genesis options (:data:`rocklab.genesis.specimen.GENESIS_FIELDS`) applied to
    every specimen.

    Returns
    -------
    dict
        ``seed``; ``ucs``: {strain, stress, ucs_mpa, young_gpa, poisson} when run;
        ``tensile_strength_mpa``; ``triaxial``: {sigma3: sigma1 peak}.
    """
    from rocklab.programme import Programme, run_programme

    conf = tuple(confining) if "triaxial" in tests else ()
    programme = Programme(tuple(t for t in tests if t != "triaxial" or conf), conf, velocity)
    run = run_programme(programme.spec_data(model, params, seed, fidelity, genesis or None),
                        curves="ucs" in tests)
    props = run["properties"]
    out: dict[str, Any] = {"seed": int(seed)}
    if "ucs" in tests:
        out["ucs"] = {"strain": run["ucs_curve"]["axial_strain"],
                      "stress": run["ucs_curve"]["axial_stress_mpa"],
                      "ucs_mpa": props["ucs_mpa"], "young_gpa": props["young_gpa"],
                      "poisson": props["poisson"]}
    if "brazilian" in tests:
        out["tensile_strength_mpa"] = float(props["tensile_strength_mpa"])
    if conf:
        out["triaxial"] = {float(s3): float(v) for s3, v in run["triaxial"].items()}
    return out


@dataclass
class SimulatedSet:
    """The simulated counterpart of a data set: one run per seed, of contact model ``model`` on
    specimens made with the ``genesis`` options ({} = the default genesis)."""

    params: dict[str, float]
    runs: list[dict[str, Any]]
    fidelity: str
    wall_s: float = 0.0
    model: str = "parallel_bond"
    genesis: dict = field(default_factory=dict)

    @property
    def seeds(self) -> list[int]:
        return [r["seed"] for r in self.runs]

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able copy (arrays as lists, confinements as string keys); inverse of
        :meth:`from_dict`, exact for float64 values (JSON keeps their shortest repr)."""
        return {"params": dict(self.params), "fidelity": self.fidelity, "model": self.model,
                "genesis": dict(self.genesis), "wall_s": float(self.wall_s),
                "runs": [plain(r) for r in self.runs]}

    @classmethod
    def from_dict(cls, raw: dict[str, Any]) -> "SimulatedSet":
        """The set :meth:`to_dict` wrote (UCS curves back to arrays, triaxial confinements back
        to float MPa keys)."""
        runs = []
        for r in raw["runs"]:
            r = dict(r)
            if "ucs" in r:
                r["ucs"] = dict(r["ucs"], strain=np.asarray(r["ucs"]["strain"], float),
                                stress=np.asarray(r["ucs"]["stress"], float))
            if "triaxial" in r:
                r["triaxial"] = {float(k): float(v) for k, v in r["triaxial"].items()}
            runs.append(r)
        return cls(dict(raw["params"]), runs, raw["fidelity"], float(raw.get("wall_s", 0.0)),
                   raw.get("model", "parallel_bond"), dict(raw.get("genesis") or {}))

    @property
    def n_tests(self) -> int:
        """Simulated lab tests (a triaxial test counts once per confinement, as in calibration)."""
        return sum(("ucs" in r) + ("tensile_strength_mpa" in r) + len(r.get("triaxial", {}))
                   for r in self.runs)

    def ucs_curves(self) -> list[tuple[np.ndarray, np.ndarray]]:
        return [(np.asarray(r["ucs"]["strain"]), np.asarray(r["ucs"]["stress"]))
                for r in self.runs if "ucs" in r]

    def ucs_values(self) -> np.ndarray:
        return np.array([r["ucs"]["ucs_mpa"] for r in self.runs if "ucs" in r])

    def young_values(self) -> np.ndarray:
        return np.array([r["ucs"]["young_gpa"] for r in self.runs if "ucs" in r])

    def ts_values(self) -> np.ndarray:
        return np.array([r["tensile_strength_mpa"] for r in self.runs if "tensile_strength_mpa" in r])

    def peaks(self) -> tuple[np.ndarray, np.ndarray]:
        """(sigma3, sigma1) per seed, the UCS at sigma3 = 0 included."""
        s3, s1 = [], []
        for r in self.runs:
            if "ucs" in r:
                s3.append(0.0)
                s1.append(r["ucs"]["ucs_mpa"])
            for k, v in r.get("triaxial", {}).items():
                s3.append(float(k))
                s1.append(v)
        return np.asarray(s3), np.asarray(s1)

    def groups(self) -> dict[tuple[str, float], list[float]]:
        g: dict[tuple[str, float], list[float]] = {}
        for r in self.runs:
            if "ucs" in r:
                g.setdefault(("ucs", 0.0), []).append(r["ucs"]["ucs_mpa"])
            if "tensile_strength_mpa" in r:
                g.setdefault(("brazilian", 0.0), []).append(r["tensile_strength_mpa"])
            for k, v in r.get("triaxial", {}).items():
                g.setdefault(("triaxial", float(k)), []).append(v)
        return g

    def friction_angles(self) -> np.ndarray:
        """Mohr–Coulomb friction angle per seed (:func:`rocklab.mechanics.rock_envelope` of that
        seed's UCS and triaxial peaks)."""
        from rocklab.mechanics import rock_envelope

        out = []
        for r in self.runs:
            tri = r.get("triaxial", {})
            ucs = float(r["ucs"]["ucs_mpa"]) if "ucs" in r else None
            if len(tri) + (ucs is not None) >= 2:
                out.append(rock_envelope(ucs, [float(k) for k in tri],
                                         list(tri.values()))["friction_angle_deg"])
        return np.asarray(out, float)

    def properties(self) -> dict[str, float]:
        """Seed means of the six data-set properties the runs give: UCS, TS [MPa], E [GPa],
        nu [-], and theta [deg] and C [MPa] of each seed's Mohr–Coulomb line through its UCS
        and confined peaks (:func:`rocklab.mechanics.rock_envelope`, as the paper, the runner
        and the calibration fit them)."""
        from rocklab.mechanics import rock_envelope

        cols: dict[str, list[float]] = {}
        for r in self.runs:
            if "ucs" in r:
                for k in ("ucs_mpa", "young_gpa", "poisson"):
                    cols.setdefault(k, []).append(float(r["ucs"][k]))
            if "tensile_strength_mpa" in r:
                cols.setdefault("tensile_strength_mpa", []).append(float(r["tensile_strength_mpa"]))
            tri = r.get("triaxial", {})
            if len(tri) >= 2:
                ucs = float(r["ucs"]["ucs_mpa"]) if "ucs" in r else None
                line = rock_envelope(ucs, [float(k) for k in tri], list(tri.values()))
                for k in ("friction_angle_deg", "cohesion_mpa"):
                    cols.setdefault(k, []).append(float(line[k]))
        return {k: float(np.nanmean(v)) for k, v in cols.items()}

    def intercept_ratio(self) -> float | None:
        """Envelope intercept ratio ``R`` [-] of the seed means: the Mohr–Coulomb line through
        the mean UCS and the mean triaxial peaks (:func:`rocklab.mechanics.rock_envelope`, the
        fit of the reach tables and of the paper) at sigma3 = 0, over the mean UCS; None
        without a UCS or with fewer than two confinements."""
        from rocklab.mechanics import rock_envelope

        u = self.ucs_values()
        g = {k[1]: np.mean(v) for k, v in self.groups().items() if k[0] == "triaxial"}
        if not u.size or len(g) < 2:
            return None
        line = rock_envelope(float(u.mean()), list(g), list(g.values()))
        return float(line["intercept_mpa"] / u.mean())


_TESTS_SIMULATED = [0]
"""Running count of the lab tests :func:`simulate` ran in this process (read by diagnose)."""


def tests_simulated() -> int:
    """Lab tests :func:`simulate` has run in this process so far."""
    return _TESTS_SIMULATED[0]


def count_tests(n: int) -> None:
    """Add ``n`` lab tests run outside :func:`simulate` (an extension's calibration) to the
    running count."""
    _TESTS_SIMULATED[0] += int(n)


def simulate(params: dict, seeds: Sequence[int], fidelity: str, tests: tuple[str, ...],
             confining: tuple[float, ...], executor=None, *, model: str = "parallel_bond",
             genesis: dict | None = None) -> SimulatedSet:
    """Run :func:`simulate_seed` over ``seeds`` (through ``executor.map`` if given) with
    contact model ``model`` on specimens made with the ``genesis`` options."""
    t0 = time.perf_counter()
    genesis = dict(genesis or {})
    args = [(dict(params), int(s), fidelity, tests, confining, PLATEN_VELOCITY_M_S, model,
             genesis or None)
            for s in seeds]
    if executor is None:
        runs = [simulate_seed(*a) for a in args]
    else:
        runs = list(executor.map(simulate_seed, *zip(*args)))
    sim = SimulatedSet(dict(params), runs, fidelity, time.perf_counter() - t0, model, genesis)
    _TESTS_SIMULATED[0] += sim.n_tests
    return sim


def sim_summary(sim: SimulatedSet) -> dict:
    """Mean and seed sd of UCS, E and TS, the mean friction angle, the seeds and wall time."""
    out: dict[str, Any] = {"seeds": sim.seeds, "wall_s": sim.wall_s, "model": sim.model,
                           "genesis": sim.genesis}
    for name, vals in (("ucs_mpa", sim.ucs_values()), ("young_gpa", sim.young_values()),
                       ("tensile_strength_mpa", sim.ts_values())):
        if vals.size:
            out[name] = {"mean": float(vals.mean()),
                         "std": float(vals.std(ddof=1)) if vals.size > 1 else None}
    sf = sim.friction_angles()
    if sf.size:
        out["friction_angle_deg"] = {"mean": float(np.nanmean(sf))}
    return out
