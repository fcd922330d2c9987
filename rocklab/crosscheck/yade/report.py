"""Output of the cross-check: the raw file ``results.json``, the tables rendered from it, the
figures, and the staleness check of a committed raw file against a fresh run.

``results.json`` is the only primary output: ``{"schema", "meta", "rows"}`` with ``meta``
holding the git commit the run was made on (``rocklab_git``), the size, the YADE version and the
timings. ``results.md`` and ``results.csv`` are rendered from it by :func:`render`, so every
row of a committed table comes from a committed raw file.
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from .compare import ROW_FIELDS

SCHEMA = "rocklab.crosscheck.yade/2"
#: relative tolerance [%] of the staleness check for a row with no stated tolerance
CHECK_TOL_DEFAULT = 0.1


def _json_default(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return float(v)


def write_results(rows: list[dict], out_dir: Path, meta: dict) -> Path:
    """Write ``results.json`` (the raw file), then render ``results.md`` / ``results.csv``."""
    out_dir = Path(out_dir)
    doc = {"schema": SCHEMA, "meta": meta, "rows": rows}
    path = out_dir / "results.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=1, default=_json_default) + "\n")
    tmp.replace(path)
    render(path, out_dir)
    return path


def load_results(path: Path) -> dict:
    """Read a ``results.json`` written by :func:`write_results`."""
    path = Path(path)
    doc = json.loads(path.read_text())
    if not isinstance(doc, dict) or doc.get("schema") != SCHEMA or "rows" not in doc:
        raise ValueError(f"{path}: not a rocklab YADE cross-check raw file (schema {SCHEMA})")
    return doc


def render(results_json: Path, out_dir: Path | None = None) -> None:
    """Render ``results.md`` and ``results.csv`` beside (or into ``out_dir``) from the raw file."""
    results_json = Path(results_json)
    out_dir = Path(out_dir) if out_dir is not None else results_json.parent
    doc = load_results(results_json)
    rows, meta = doc["rows"], doc["meta"]
    with open(out_dir / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=ROW_FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else r[k]) for k in ROW_FIELDS})

    def fmt(v, pct=False):
        if v is None:
            return "–"
        if pct:
            return f"{v:+.3f}" if abs(v) < 10 else f"{v:+.1f}"
        return f"{v:.6g}"

    val = [r for r in rows if r.get("role", "validation") == "validation"]
    setup = [r for r in rows if r.get("role") == "setup"]
    n_ok = sum(r["passed"] for r in val)

    def table(sel):
        out = ["| case | quantity | rocklab | YADE | closed form | diff % | tol % | closed % | pass |",
               "|---|---|---|---|---|---|---|---|---|"]
        for r in sel:
            out.append(f"| {r['case']} | {r['quantity']} | {fmt(r['rocklab'])} | {fmt(r['yade'])} | "
                       f"{fmt(r['closed_form'])} | {fmt(r['difference_percent'], True)} | "
                       f"{fmt(r['tolerance_percent'])} | {fmt(r['diff_closed_form_percent'], True)} | "
                       f"{'yes' if r['passed'] else '**NO**'} |")
        return out

    parts = results_json.resolve().parts
    shown = ("/".join(parts[len(parts) - 1 - parts[::-1].index("validation"):]) if "validation" in parts
             else results_json.name)
    lines = ["# rocklab vs YADE 2023.02a: results",
             "",
             f"Rendered from `{results_json.name}` (the raw file, committed beside this table), "
             f"written by `rocklab validate yade --size {meta['sizes']}` "
             f"(`rocklab.crosscheck.yade.run_all`) on rocklab commit "
             f"`{meta.get('rocklab_git', 'unknown')}`, YADE {meta.get('yade_version')}, started "
             f"{meta.get('started_utc', '?')}, wall time {meta['wall_s']:.0f} s. "
             f"{n_ok} of {len(val)} validation checks passed"
             + (f"; {sum(r['passed'] for r in setup)} of {len(setup)} set-up checks passed." if setup else "."),
             "",
             "Re-check it (fails, naming the row, when a fresh run differs from a committed figure "
             "by more than the row's tolerance):",
             "",
             f"    rocklab validate yade --size {meta['sizes']} --check {shown}",
             "",
             "difference = rocklab vs YADE (vs the closed form where YADE has no value); "
             "'closed' = rocklab vs the closed form. Bounds: `>=`/`<=` rows pass when rocklab lies "
             "on the right side of the YADE value within the tolerance.",
             ""]
    lines += ["## Validation checks", ""] + table(val)
    if setup:
        lines += ["", "## Set-up checks (not validation)", "",
                  "Both codes start from the same exported state: these rows compare that copied "
                  "state with itself and only show that the export is faithful.", ""] + table(setup)
    lines += ["", "## Notes per row", ""]
    for r in rows:
        if r["note"]:
            lines.append(f"* {r['case']} — {r['quantity']}: {r['note']}")
    lines += ["", "## Run information", "", "```", json.dumps(meta, indent=1, default=_json_default), "```", ""]
    (out_dir / "results.md").write_text("\n".join(lines))


def write_index(root: Path) -> Path:
    """Write ``root/results.md``: one line per committed raw file ``root/*/results.json`` (size,
    commit, checks passed), so the top-level page carries no figure of its own."""
    root = Path(root)
    lines = ["# rocklab vs YADE 2023.02a: committed results", "",
             "Rendered by `rocklab.crosscheck.yade.report.write_index` from the raw files below; "
             "each folder's `results.md` is rendered from its `results.json`. Re-check one with "
             "`rocklab validate yade --size SIZE --check validation/yade/SIZE/results.json`.", "",
             "| raw file | size | rocklab commit | YADE | started (UTC) | validation checks passed "
             "| set-up checks passed |", "|---|---|---|---|---|---|---|"]
    for f in sorted(root.glob("*/results.json")):
        doc = load_results(f)
        m, rows = doc["meta"], doc["rows"]
        val = [r for r in rows if r.get("role", "validation") == "validation"]
        st = [r for r in rows if r.get("role") == "setup"]
        lines.append(f"| [`{f.relative_to(root)}`]({f.parent.name}/results.md) | {m.get('sizes')} | "
                     f"`{m.get('rocklab_git')}` | {m.get('yade_version')} | {m.get('started_utc')} | "
                     f"{sum(r['passed'] for r in val)} / {len(val)} | {sum(r['passed'] for r in st)} / {len(st)} |")
    lines += ["", "No other size has a committed raw file at this commit: the full size "
              "(`--size full`, 12 packings, about 30 min on 2 free cores) is run on demand.", ""]
    out = root / "results.md"
    out.write_text("\n".join(lines))
    return out


def _rel(a, b) -> float:
    if a is None or b is None:
        return 0.0 if a is None and b is None else math.inf
    if a == b:
        return 0.0
    return 100.0 * abs(a - b) / max(abs(b), 1e-300)


def check_against(committed: dict, fresh: dict) -> list[str]:
    """Staleness check: one message per committed figure that a fresh run does not reproduce.

    A row (matched on ``case`` + ``quantity``) is stale when its rocklab value, its YADE value or
    its closed form differs from the fresh run's by more than the row's stated tolerance (relative,
    in %; :data:`CHECK_TOL_DEFAULT` where the row states none), when its difference column moved
    by more than that tolerance (percentage points), or when it passed and fails now (or the
    reverse). Rows present on one side only are reported too.
    """
    key = lambda r: (r["case"], r["quantity"])  # noqa: E731
    old = {key(r): r for r in committed["rows"]}
    new = {key(r): r for r in fresh["rows"]}
    msgs = []
    for k, r in old.items():
        if k not in new:
            msgs.append(f"{k[0]} | {k[1]}: in the committed file, not produced by the fresh run")
            continue
        f = new[k]
        tol = r.get("tolerance_percent")
        tol = CHECK_TOL_DEFAULT if tol is None else float(tol)
        for field in ("rocklab", "yade", "closed_form"):
            d = _rel(f.get(field), r.get(field))
            if d > tol:
                msgs.append(f"{k[0]} | {k[1]}: {field} committed {r.get(field)!r}, fresh {f.get(field)!r} "
                            f"(differ by {d:.3g} %, tolerance {tol:g} %)")
        a, b = r.get("difference_percent"), f.get("difference_percent")
        if a is not None and b is not None and abs(a - b) > tol:
            msgs.append(f"{k[0]} | {k[1]}: difference committed {a:+.3f} %, fresh {b:+.3f} % "
                        f"(moved by {abs(a - b):.3g} points, tolerance {tol:g} %)")
        if bool(r["passed"]) != bool(f["passed"]):
            msgs.append(f"{k[0]} | {k[1]}: committed {'passed' if r['passed'] else 'failed'}, fresh run "
                        f"{'passed' if f['passed'] else 'failed'} (diff {b} %, tolerance {f.get('tolerance_percent')} %)")
        ft = f.get("tolerance_percent")
        if (ft is None) != (r.get("tolerance_percent") is None) or (
                ft is not None and abs(ft - tol) > 1e-9 * max(1.0, tol)):
            msgs.append(f"{k[0]} | {k[1]}: tolerance committed {r.get('tolerance_percent')} %, fresh {ft} %")
    for k in new:
        if k not in old:
            msgs.append(f"{k[0]} | {k[1]}: produced by the fresh run, missing from the committed file")
    return msgs


def make_figures(out_dir: Path, specs, rk, yo, curves, asm) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    # ---- case 1
    fig, ax = plt.subplots(1, 4, figsize=(16, 3.8))
    panels = [("tp_tension", "dn_m", "N_N", "opening [um]", "N [kN]", 1e6, 1e-3),
              ("tp_shear", "ds_m", "S_N", "shear displacement [um]", "|S| [kN]", 1e6, 1e-3),
              ("tp_shear_compression", "ds_m", "S_N", "shear displacement [um]", "|S| [kN]", 1e6, 1e-3),
              ("tp_bending", "theta_rad", "M_Nm", "relative rotation [mrad]", "|M| [N m]", 1e3, 1.0)]
    for a, (key, xk, yk, xl, yl, sx, sy) in zip(ax, panels):
        for src, lab, sty in ((yo[key]["history"], "YADE", dict(lw=4, alpha=0.4, color="C1")),
                              (rk[key]["history"], "rocklab", dict(lw=1.2, color="C0"))):
            ph = np.asarray(src["phase"])
            m = ph == "main"
            a.plot(sx * np.asarray(src[xk])[m], sy * np.abs(np.asarray(src[yk])[m]), label=lab, **sty)
        if key == "tp_bending":
            h = rk["tp_bending_beta1"]["history"]
            a.plot(sx * np.asarray(h[xk]), sy * np.abs(np.asarray(h[yk])), "k--", lw=1,
                   label="rocklab beta=1")
        a.set_xlabel(xl)
        a.set_ylabel(yl)
        a.set_title(key.replace("tp_", ""))
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_dir / "fig_two_particle.png", dpi=110)
    plt.close(fig)
    # ---- case 2 confined
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for n, k in enumerate(asm):
        for code, sty in (("yade", dict(lw=4, alpha=0.35)), ("rocklab", dict(lw=1.2))):
            h = (yo if code == "yade" else rk)[f"asm_confined_{k}"]["history"]
            ea = 100 * np.asarray(h["eps_a"])
            ax[0].plot(ea, np.asarray(h["sig_yy_Pa"]) / 1e6, color=f"C{n}", **sty,
                       label=f"{code} seed {k}")
            ax[1].plot(ea, np.asarray(h["sig_xx_Pa"]) / 1e6, color=f"C{n}", **sty)
    ax[0].set_ylabel("sigma_yy [MPa]")
    ax[1].set_ylabel("sigma_xx [MPa]")
    for a in ax:
        a.set_xlabel("eps_a [%]")
    ax[0].legend(fontsize=7)
    ax[0].set_title("confined compression (thick: YADE, thin: rocklab)")
    fig.tight_layout()
    fig.savefig(out_dir / "fig_assembly_confined.png", dpi=110)
    plt.close(fig)
    # ---- case 2 biaxial
    g = 100 * curves["grid"]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    for code, col in (("rocklab", "C0"), ("yade", "C1")):
        c = curves[code]  # the packings as given, one curve each
        for k in range(c["q"].shape[0]):
            ax[0].plot(g, c["q"][k] / 1e3, color=col, lw=0.6, alpha=0.5)
            ax[1].plot(g, 100 * c["ev"][k], color=col, lw=0.6, alpha=0.5)
            ax[2].plot(g, c["cn"][k], color=col, lw=0.6, alpha=0.5)
        m = curves[f"{code}_mean"]  # every run of every packing (perturbed copies included)
        ax[0].plot(g, m["q"] / 1e3, color=col, lw=2.5, label=f"{code} ensemble mean")
        ax[1].plot(g, 100 * m["ev"], color=col, lw=2.5, label=f"{code} ensemble mean")
        ax[2].plot(g, m["cn"], color=col, lw=2.5, label=f"{code} ensemble mean")
    ax[0].set_ylabel("q = sig_yy - sig_xx [kPa]")
    ax[1].set_ylabel("eps_v [%] (compression +)")
    ax[2].set_ylabel("coordination (touching pairs)")
    for a in ax:
        a.set_xlabel("eps_a [%]")
        a.legend(fontsize=8)
    ax[0].set_title(f"biaxial, {len(asm)} packings (thin: each, as given)")
    fig.tight_layout()
    fig.savefig(out_dir / "fig_assembly_biaxial.png", dpi=110)
    plt.close(fig)
    # ---- case 3
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    for a, items, title in (
            (ax[0], [("bond_only", "bond_only")], "bond-only, genesis specimen"),
            (ax[1], [("hex", "hex")], "bond-only, hexagonal lattice"),
            (ax[2], [("bilinear", "bilinear"), ("mu05", "mu")], "full PBM")):
        for n, (rkey, ykey) in enumerate(items):
            hy = yo[ykey]["history"]
            hr = rk[rkey]["history"]
            lab_y = "YADE " + ykey
            lab_r = "rocklab " + ("mu=0.5" if rkey == "mu05" else ("mu=0" if rkey == "bilinear" else rkey))
            a.plot(100 * np.asarray(hy["eps_a"]), np.asarray(hy["sig_a_Pa"]) / 1e6, color=f"C{2 * n + 1}",
                   lw=4, alpha=0.4, label=lab_y)
            a.plot(100 * np.asarray(hr["eps_a"]), np.asarray(hr["sig_a_Pa"]) / 1e6, color=f"C{2 * n}",
                   lw=1.2, label=lab_r)
        a.set_xlabel("eps_a (platens) [%]")
        a.set_ylabel("sigma_a [MPa]")
        a.set_title(title)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_dir / "fig_bonded.png", dpi=110)
    plt.close(fig)




def main(argv: list[str] | None = None) -> int:
    """``python -m rocklab.crosscheck.yade.report [ROOT]``: re-render every committed
    ``ROOT/*/results.json`` into its ``results.md`` / ``results.csv`` and the index
    ``ROOT/results.md`` (default ROOT ``validation/yade``), from the raw files alone (no run,
    no YADE). ``rocklab validate all`` uses it to prove the committed tables are not stale."""
    import sys

    args = sys.argv[1:] if argv is None else argv
    root = Path(args[0] if args else "validation/yade")
    raws = sorted(root.glob("*/results.json"))
    if not raws:
        print(f"error: no {root}/*/results.json", file=sys.stderr)
        return 2
    for raw in raws:
        render(raw)
    write_index(root)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
