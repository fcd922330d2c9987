"""Experimental designs for parameter studies.

Orthogonal arrays come from pyDOE3's catalogue (NIST tables), full factorials from pyDOE3 and
Latin hypercubes from :mod:`scipy.stats.qmc`; this module only adds names, checks and the
mapping from level codes to physical factor values.

Dang et al. (2021) design their calibration study with the L32(4^9) orthogonal table (their
Table 5): nine micro-parameters at four levels each (their Table 4) in 32 runs. pyDOE3 ships
this array as ``L32(2^1 4^9)``; dropping its 2-level column 0 leaves a strength-2 L32(4^9).

Level codes are zero-based integers (``0 .. r-1``) in every array returned here.

Notes
-----
Three entries of pyDOE3 1.6.2's catalogue are mislabelled or broken, which this module corrects
(see :data:`CATALOGUE` and the tests):

* ``"L27(2^1 3^12)"`` actually holds 13 three-level columns; it is exposed as ``"L27(3^13)"``.
* ``"L36(3^23)"`` actually holds 11 two-level then 12 three-level columns; it is exposed as
  ``"L36(2^11 3^12)"`` (and ``"L36(3^12)"`` with the 2-level columns dropped).
* ``"L64(2^31)"`` has only 33 distinct rows and is not strength-2 orthogonal; it is refused.

References
----------
Dang, Z., et al. (2021). Calibration of microparameters of the parallel-bond model for Barun
dolomite (PFC2D, orthogonal design, ANOVA). Section 3.3, Tables 4 and 5.
"""
from __future__ import annotations

import itertools
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from rocklab.data.reference import paper_table_path

__all__ = [
    "CATALOGUE",
    "PAPER_TABLE5_CSV",
    "PAPER_FACTORS",
    "OrthogonalityReport",
    "orthogonal_array",
    "list_orthogonal_arrays",
    "full_factorial",
    "latin_hypercube",
    "is_strength2_orthogonal",
    "orthogonality_report",
    "apply_levels",
    "level_codes",
    "check_paper_table5",
]

#: Reference data of Dang et al. (2021), Table 5 (read-only, shared with the project).
PAPER_TABLE5_CSV = paper_table_path("table5")

#: Factor columns of Dang et al. (2021), Table 4, in the column order of Table 5.
PAPER_FACTORS = (
    "Ec_GPa", "Ec_bond_GPa", "kn_ks", "kn_ks_bond", "sigma_c_bond_MPa",
    "K_sigma", "mu", "phi_bond_deg", "lambda",
)

#: Our name -> (pyDOE3 catalogue name, columns kept as a slice). Names state the real contents.
CATALOGUE: dict[str, tuple[str, slice]] = {
    "L4(2^3)": ("L4(2^3)", slice(None)),
    "L8(2^7)": ("L8(2^7)", slice(None)),
    "L9(3^4)": ("L9(3^4)", slice(None)),
    "L12(2^11)": ("L12(2^11)", slice(None)),
    "L16(2^15)": ("L16(2^15)", slice(None)),
    "L16(4^5)": ("L16(4^5)", slice(None)),
    "L18(6^1 3^6)": ("L18(6^1 3^6)", slice(None)),
    "L25(5^6)": ("L25(5^6)", slice(None)),
    "L27(3^13)": ("L27(2^1 3^12)", slice(None)),  # pyDOE3 label is wrong: 13 columns, all 3-level
    "L32(2^31)": ("L32(2^31)", slice(None)),
    "L32(2^1 4^9)": ("L32(2^1 4^9)", slice(None)),
    "L32(4^9)": ("L32(2^1 4^9)", slice(1, None)),  # Dang et al. (2021), Table 5
    "L36(2^11 3^12)": ("L36(3^23)", slice(None)),  # pyDOE3 label is wrong
    "L36(3^12)": ("L36(3^23)", slice(11, None)),
    "L50(2^1 5^11)": ("L50(2^1 5^11)", slice(None)),
    "L50(5^11)": ("L50(2^1 5^11)", slice(1, None)),
    "L54(2^1 3^25)": ("L54(2^1 3^25)", slice(None)),
    "L54(3^25)": ("L54(2^1 3^25)", slice(1, None)),
    "L64(4^21)": ("L64(4^21)", slice(None)),
    "L81(3^40)": ("L81(3^40)", slice(None)),
}

# pyDOE3's own labels accepted as aliases of the corrected names
_ALIASES = {"L27(2^1 3^12)": "L27(3^13)", "L36(3^23)": "L36(2^11 3^12)"}
_BROKEN = {"L64(2^31)": "pyDOE3 1.6.2's L64(2^31) has only 33 distinct rows and is not "
                        "strength-2 orthogonal; use 'L64(4^21)' or 'L32(2^31)'"}


def list_orthogonal_arrays() -> list[str]:
    """Names accepted by :func:`orthogonal_array`, smallest first."""
    return list(CATALOGUE)


def orthogonal_array(name: str) -> np.ndarray:
    """Return a named orthogonal array as zero-based level codes.

    Parameters
    ----------
    name : str
        Taguchi name such as ``"L32(4^9)"`` (the design of Dang et al. 2021, Table 5),
        ``"L9(3^4)"``, ``"L16(4^5)"``; see :func:`list_orthogonal_arrays`. A bare ``"L9"`` is
        accepted when only one catalogue entry has that run count.

    Returns
    -------
    numpy.ndarray of int, shape (n_runs, n_columns)
        Level codes ``0 .. r-1``; a fresh copy (safe to modify).

    Raises
    ------
    ValueError
        Unknown, ambiguous or known-broken name.

    Examples
    --------
    >>> orthogonal_array("L32(4^9)").shape
    (32, 9)
    """
    from pyDOE3 import get_orthogonal_array

    key = name.replace(" ", "").upper()
    canon = {k.replace(" ", "").upper(): k for k in (*CATALOGUE, *_ALIASES, *_BROKEN)}
    if key in canon:
        full = canon[key]
    elif re.fullmatch(r"L\d+", key):
        hits = [k for k in CATALOGUE if k.split("(")[0].upper() == key]
        if len(hits) != 1:
            raise ValueError(f"orthogonal array {name!r} is ambiguous or unknown; "
                             f"choose one of {hits or list(CATALOGUE)}")
        full = hits[0]
    else:
        raise ValueError(f"unknown orthogonal array {name!r}; available: {', '.join(CATALOGUE)}")
    if full in _BROKEN:
        raise ValueError(_BROKEN[full])
    full = _ALIASES.get(full, full)
    source, cols = CATALOGUE[full]
    return np.array(get_orthogonal_array(source)[:, cols], dtype=int, copy=True)


def full_factorial(levels: Sequence[int]) -> np.ndarray:
    """Full factorial design as zero-based level codes.

    Parameters
    ----------
    levels : sequence of int
        Number of levels of each factor, e.g. ``[4, 4, 3]``.

    Returns
    -------
    numpy.ndarray of int, shape (prod(levels), len(levels))
        First column varies fastest (pyDOE3 ``fullfact`` order).
    """
    from pyDOE3 import fullfact

    levels = [int(v) for v in levels]
    if not levels or min(levels) < 1:
        raise ValueError(f"full_factorial needs at least one factor with >= 1 level, got {levels}")
    return np.asarray(fullfact(levels), dtype=float).round().astype(int)


def latin_hypercube(n: int, bounds: Mapping[str, tuple[float, float]] | Sequence[tuple[float, float]],
                    seed: int | np.random.Generator | None = None) -> pd.DataFrame | np.ndarray:
    """Latin hypercube sample scaled to bounds (:class:`scipy.stats.qmc.LatinHypercube`).

    Parameters
    ----------
    n : int
        Number of runs.
    bounds : mapping name -> (low, high) or sequence of (low, high)
        Range of each factor in its physical unit.
    seed : int or numpy.random.Generator, optional
        Randomness source; the same seed gives the same sample.

    Returns
    -------
    pandas.DataFrame (mapping input, one column per name) or numpy.ndarray, shape (n, d)
    """
    from scipy.stats import qmc

    names = list(bounds) if isinstance(bounds, Mapping) else None
    pairs = [bounds[k] for k in names] if names is not None else list(bounds)
    lo = np.array([float(p[0]) for p in pairs])
    hi = np.array([float(p[1]) for p in pairs])
    if n < 1 or not len(pairs):
        raise ValueError("latin_hypercube needs n >= 1 and at least one factor")
    if np.any(hi <= lo):
        bad = [names[i] if names else i for i in np.flatnonzero(hi <= lo)]
        raise ValueError(f"latin_hypercube: upper bound must exceed lower bound for {bad}")
    unit = qmc.LatinHypercube(d=len(pairs), rng=seed).random(n)
    sample = qmc.scale(unit, lo, hi)
    return pd.DataFrame(sample, columns=names) if names is not None else sample


def level_codes(array: np.ndarray | pd.DataFrame) -> np.ndarray:
    """Replace each column's distinct values by their rank ``0 .. r-1`` (sorted order)."""
    values = array.to_numpy() if isinstance(array, pd.DataFrame) else np.asarray(array)
    if values.ndim != 2:
        raise ValueError(f"a design must be 2-D (runs x columns), got shape {values.shape}")
    out = np.empty(values.shape, dtype=int)
    for j in range(values.shape[1]):
        _, out[:, j] = np.unique(values[:, j], return_inverse=True)
    return out


@dataclass(frozen=True)
class OrthogonalityReport:
    """Result of a strength-2 orthogonality check.

    Attributes
    ----------
    orthogonal : bool
        Every pair of columns shows every level pair equally often.
    n_runs : int
    levels : tuple of int
        Number of distinct levels of each column.
    defects : list of (str, str, int, int)
        Offending column pairs with the min and max count of their level-pair table.
    columns : tuple of str
    """

    orthogonal: bool
    n_runs: int
    levels: tuple[int, ...]
    columns: tuple[str, ...]
    defects: list[tuple[str, str, int, int]] = field(default_factory=list)


def orthogonality_report(array: np.ndarray | pd.DataFrame) -> OrthogonalityReport:
    """Check strength-2 orthogonality column pair by column pair.

    A design is orthogonal of strength 2 when, for every pair of columns (i, j) with r_i and
    r_j levels, each of the r_i * r_j level combinations occurs exactly n / (r_i r_j) times.
    This is what makes the factor sums of squares of Dang et al. (2021), eq. (8), additive.
    A single column must be balanced (each level n / r times).
    """
    codes = level_codes(array)
    names = (tuple(str(c) for c in array.columns) if isinstance(array, pd.DataFrame)
             else tuple(str(j + 1) for j in range(codes.shape[1])))
    n, m = codes.shape
    r = tuple(int(codes[:, j].max()) + 1 for j in range(m))
    defects: list[tuple[str, str, int, int]] = []
    if m == 1:
        counts = np.bincount(codes[:, 0], minlength=r[0])
        if counts.min() != counts.max():
            defects.append((names[0], names[0], int(counts.min()), int(counts.max())))
    for i, j in itertools.combinations(range(m), 2):
        counts = np.bincount(codes[:, i] * r[j] + codes[:, j], minlength=r[i] * r[j])
        if counts.min() != counts.max():
            defects.append((names[i], names[j], int(counts.min()), int(counts.max())))
    return OrthogonalityReport(not defects, n, r, names, defects)


def is_strength2_orthogonal(array: np.ndarray | pd.DataFrame) -> bool:
    """True when every pair of columns has every level pair equally often.

    Parameters
    ----------
    array : array-like or DataFrame, shape (n_runs, n_columns)
        Level codes or physical values (each column's distinct values are its levels).
    """
    return orthogonality_report(array).orthogonal


def apply_levels(array: np.ndarray | str, factors: Mapping[str, Sequence[float]]) -> pd.DataFrame:
    """Map level codes to physical factor values.

    Factors are assigned to the array's columns in order (first factor -> column 1); unused
    trailing columns are dropped, as in a Taguchi assignment.

    Parameters
    ----------
    array : numpy.ndarray of int or str
        Zero-based level codes (n_runs, n_columns), or a name for :func:`orthogonal_array`.
    factors : mapping name -> sequence of level values
        E.g. ``{"Ec_GPa": [5, 15, 25, 35], ...}`` (Dang et al. 2021, Table 4).

    Returns
    -------
    pandas.DataFrame, shape (n_runs, len(factors))
        One column per factor, in the order given.

    Raises
    ------
    ValueError
        More factors than columns, or a factor's number of levels differs from its column's,
        e.g. ``factor 'mu' has 3 levels but column 7 of L32(4^9) has 4``.
    """
    label = array if isinstance(array, str) else "the array"
    codes = orthogonal_array(array) if isinstance(array, str) else np.asarray(array)
    if codes.ndim != 2 or not np.issubdtype(codes.dtype, np.integer) or codes.min() < 0:
        raise ValueError("apply_levels needs a 2-D array of zero-based integer level codes")
    if len(factors) > codes.shape[1]:
        raise ValueError(f"{len(factors)} factors but {label} has only {codes.shape[1]} columns")
    out = {}
    for j, (name, values) in enumerate(factors.items()):
        values = list(values)
        r = int(codes[:, j].max()) + 1
        if len(values) != r:
            raise ValueError(f"factor {name!r} has {len(values)} levels but column {j + 1} of "
                             f"{label} has {r}")
        out[name] = np.asarray(values)[codes[:, j]]
    return pd.DataFrame(out)


def check_paper_table5(path: str | Path = PAPER_TABLE5_CSV) -> OrthogonalityReport:
    """Check that the design of Dang et al. (2021), Table 5, is a strength-2 L32(4^9).

    Reads the first 10 columns of the CSV (``run`` and the nine factors of Table 4). ``run``
    is the run index, not a factor, so the check covers the nine factor columns.

    Returns
    -------
    OrthogonalityReport
        ``orthogonal`` is True for the published table (every pair of factors shows each of the
        16 level pairs exactly twice); ``defects`` would name the offending pairs otherwise.
    """
    table = pd.read_csv(path).iloc[:, :10]
    design = table.drop(columns=[c for c in ("run", "run_id") if c in table.columns])
    return orthogonality_report(design)
