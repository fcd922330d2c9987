"""The converter of an NGC-Ucar Toolkit failure-stress file into a ``dataset.yaml``.

The files (LuisArlegui/new_griffith_ucar_combined_failure_criterion, ``data/*.csv``): line 1
the dataset identifier, line 2 the units (``MPa``), line 3 the header ``sigma3,sigma1``, then
one row per test, the principal stresses at failure (sigma1 >= sigma3, compression positive).
Only conventional triaxial compression rows become specimens (``test: triaxial``,
``confining_mpa`` = sigma3, ``peak_stress_mpa`` = sigma1); :data:`DATASETS` says
which rows those are (each data set's NOTES.md why). Besides the file, :func:`convert` prints the diagnostics its
NOTES.md quotes: the rows, and Mohr-Coulomb and Hoek-Brown fits of each fit set.

Tension is negative. No specimen ids, sizes or curves are given. A file mixes two kinds of
tests (each data set's NOTES.md):

* conventional triaxial compression (sigma2 = sigma3 = confining pressure, sigma1 = axial):
  the sigma3 column holds the round confining-pressure values;
* triaxial extension / extension-fracture tests (sigma1 = sigma2 = confining pressure,
  sigma3 = axial stress, often tensile): the sigma1 column holds the round confining values.

Only the compression rows can be expressed in ``dataset.yaml``. The extension rows are kept in
``original/`` and summarised in NOTES.md; they are not written as ``triaxial`` or
``brazilian`` specimens. No unit or sign conversion is needed (MPa, compression positive in
both).
"""
from __future__ import annotations

import os

import numpy as np


def read_rows(path):
    """The identifier and the (sigma3, sigma1) rows of one file."""
    with open(path, encoding="utf-8") as f:
        lines = [l.strip() for l in f if l.strip()]
    assert lines[1] == "MPa" and lines[2].replace(" ", "") == "sigma3,sigma1", lines[:3]
    rows = [tuple(float(v) for v in l.split(",")) for l in lines[3:]]
    return lines[0], rows


def convert(folder, original, *, name, rock, source, n_rows, compression_rows, fit_sets,
            series_prefix=None):
    """Write ``folder/dataset.yaml`` from ``folder/original/<original>`` and print the
    diagnostics. ``compression_rows`` are the row indices of the compression tests,
    ``fit_sets`` {label: row indices} the subsets fitted, ``series_prefix`` {row: prefix} an
    optional prefix of a row's specimen id."""
    series_prefix = series_prefix or {}
    ident, rows = read_rows(os.path.join(folder, "original", original))
    assert len(rows) == n_rows, len(rows)
    comp = [(i, rows[i]) for i in compression_rows]
    ext = [(i, rows[i]) for i in range(len(rows)) if i not in compression_rows]
    for i, (s3, s1) in comp:
        assert s3 >= 0 and s1 > s3, (i, s3, s1)

    # specimen ids: T<sigma3>, replicates get suffix a, b, ...; series prefix if configured
    specimens = []
    for i, (s3, s1) in comp:
        base = series_prefix.get(i, "") + "T" + (f"{s3:g}".replace(".", "p"))
        specimens.append(dict(row=i, base=base, s3=s3, s1=s1))
    counts = {}
    for s in specimens:
        counts[s["base"]] = counts.get(s["base"], 0) + 1
    idx = {}
    for s in specimens:
        if counts[s["base"]] > 1:
            idx[s["base"]] = idx.get(s["base"], 0) + 1
            s["id"] = s["base"] + "abcdefgh"[idx[s["base"]] - 1]
        else:
            s["id"] = s["base"]

    y = [f"name: {name}", f"rock: {rock}", f'source: "{source}"', "specimens:"]
    for s in specimens:
        y += [f"  - id: {s['id']}", "    test: triaxial",
              f"    confining_mpa: {s['s3']:g}", f"    peak_stress_mpa: {s['s1']:g}"]
    with open(os.path.join(folder, "dataset.yaml"), "w") as f:
        f.write("\n".join(y) + "\n")

    # ---- diagnostics for NOTES.md
    print(ident)
    print("compression rows (id, sigma3, sigma1):")
    for s in specimens:
        print(f"  row {s['row']:2d}  {s['id']:8s} {s['s3']:6g} {s['s1']:7g}")
    print("extension/tension rows (sigma3, sigma1):", [r for _, r in ext])
    for label, sel in fit_sets.items():
        pts = [s for s in specimens if s["row"] in sel]
        s3 = np.array([p["s3"] for p in pts]); s1 = np.array([p["s1"] for p in pts])
        k, a0 = np.polyfit(s3, s1, 1)
        phi = np.degrees(np.arcsin((k - 1) / (k + 1)))
        c = a0 * (1 - np.sin(np.radians(phi))) / (2 * np.cos(np.radians(phi)))
        r_mc = s1 - (a0 + k * s3)
        B, A = np.polyfit(s3, (s1 - s3) ** 2, 1)
        sci = np.sqrt(A) if A > 0 else float("nan"); mi = B / sci
        pred = s3 + sci * np.sqrt(np.maximum(mi * s3 / sci + 1, 0))
        r_hb = s1 - pred
        print(f"[{label}] n={len(pts)} sigma3 {s3.min():g}..{s3.max():g} MPa")
        print(f"   MC : sigma1 = {a0:.1f} + {k:.2f} sigma3 -> phi {phi:.1f} deg, c {c:.1f} MPa, "
              f"RMS {np.sqrt(np.mean(r_mc**2)):.1f}, residuals {np.round(r_mc,1).tolist()}")
        print(f"   HB : sigma_ci {sci:.1f} MPa, mi {mi:.1f}, RMS {np.sqrt(np.mean(r_hb**2)):.1f}, "
              f"residuals {np.round(r_hb,1).tolist()}")
        o = np.argsort(s3)
        ds = np.diff(s3[o]); m = ds > 0
        print("   local slopes dsigma1/dsigma3:", np.round((np.diff(s1[o])[m] / ds[m]), 2).tolist())


#: the Toolkit repository and the commit every file was read at
REPOSITORY = "LuisArlegui/new_griffith_ucar_combined_failure_criterion"
COMMIT = "84e65149ce6345232cc97d8dc588f76d96f7cc7c"


def _source(who: str, original: str) -> str:
    """The ``source:`` of a data set compiled by Úcar et al. 2026 from ``data/<original>``."""
    return (f"{who}, as compiled in Úcar, Arlegui, Belandria & Simón 2026, J. Struct. Geol. "
            f"211:105782 (doi:10.1016/j.jsg.2026.105782); file data/{original} of {REPOSITORY} "
            f"(commit {COMMIT}), MIT License (declared in README.md and CITATION.cff; no LICENSE "
            "file among the files read), Copyright: repository authors R. Úcar, L. Arlegui, N. "
            "Belandria, J.L. Simón (no explicit copyright line in the files read)")


def _toolkit_file(original: str, rock: str, compiled: str, compression_rows: list[int],
                  more_fit_sets: dict | None = None, n_rows: int = 19) -> dict:
    """The arguments of :func:`convert` for the Toolkit file ``data/<original>``: its name in
    lower case with dashes, the source of ``compiled`` (who measured what), every compression
    row fitted, and ``more_fit_sets`` {label: rows} besides."""
    return dict(original=original, name=original.removesuffix(".csv").lower().replace("_", "-"),
                rock=rock, n_rows=n_rows, compression_rows=compression_rows,
                source=_source(f"{compiled}; full reference not given in the repository)",
                               original),
                fit_sets={"all compression": compression_rows, **(more_fit_sets or {})})


#: the data sets converted from a Toolkit file, by folder (the arguments of :func:`convert`);
#: each one's NOTES.md says why its compression rows are those
DATASETS = {
    # compression rows: sigma3 = 0.1, 5, 10, 15, 20, 30, 40, 50 (round -> confining pressure)
    "carrara_marble": _toolkit_file("Carrara_marble_McCormick_Rutter_2022.csv", "marble",
                                    "McCormick & Rutter 2022 (Carrara marble",
                                    list(range(11, 19)), {"sigma3 <= 20 MPa": list(range(11, 16))}),
    # compression rows: sigma3 = 5, 10, 11.5, 20, 30, 40, 50, 60
    "dunnville_sandstone": _toolkit_file("Dunnville_Sandstone_Tarokh_2022.csv", "sandstone",
                                         "Tarokh et al. 2022 (Dunnville sandstone",
                                         list(range(11, 19))),
}


def main(dataset: str) -> None:
    """Convert the data set in the folder ``dataset`` (a key of :data:`DATASETS`) beside this
    module: its ``original/`` file into its ``dataset.yaml``, printing the diagnostics."""
    entry = dict(DATASETS[dataset])
    convert(os.path.join(os.path.dirname(os.path.abspath(__file__)), dataset),
            entry.pop("original"), **entry)
