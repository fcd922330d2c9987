"""The written outputs of a :class:`~.pipeline.Diagnosis`: ``findings.json``, ``report.md`` and
PNG figures (:func:`write_diagnosis` writes all three)."""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from rocklab.analysis.diagnosis import effects as fx
from rocklab.analysis.diagnosis.catalogue import get_effect
from rocklab.analysis.diagnosis.pipeline import Diagnosis
from rocklab.analysis.diagnosis.simulation import sim_summary
from rocklab.jsonio import jsonable
from rocklab.mechanics import hoek_brown_fit, mohr_coulomb_fit

__all__ = ["write_diagnosis", "report_markdown", "write_figures", "write_finding_figures",
           "answer_lines", "finding_captions"]


def _extension_text(effect: str, result=None) -> str:
    eff = get_effect(effect)
    ext = eff.resolve(result)[1] if result is not None else eff.extension
    return ext.text if ext else "none known"


def _detectable_text(r) -> str:
    """What a "not found" rules out, where the check says (the curvature check's 80 % power
    threshold; ``validation/diagnosis/curvature_bound.md``)."""
    det = (r.evidence or {}).get("detectable")
    if not det:
        return ""
    return (f" — these data would find a curvature drop of {abs(det['curvature_drop_mpa']):.3g} MPa "
            f"({abs(det['curvature_drop_over_sigma_ci']):.1%} of sigma_ci) over the confinement "
            f"range with {det['power']:.0%} probability at alpha {det['alpha']:g}; smaller "
            "curvature is not ruled out")


def _cause_text(r) -> str:
    return get_effect(r.effect).resolve(r)[0]


def _fmt(v: Any) -> str:
    if v is None:
        return "–"
    if isinstance(v, float):
        return f"{v:.3g}" if math.isfinite(v) else "–"
    return str(v)


def _extension_for(d: Diagnosis, effect: str) -> dict | None:
    for e in d.extensions:
        if effect in e.get("findings", []) or e.get("effect") == effect or effect in str(
                e.get("effect", "")).split("+"):
            return e
    return None


def _gain_text(e: dict | None) -> str:
    if e is None:
        return "extension not fitted (run with --extend)"
    cv = e.get("cross_validation")
    if not cv:
        return str(e.get("verdict", "no cross-validation"))
    lo, hi = cv["ci"]
    return (f"cross-validated held-out gain {_fmt(cv['held_out_gain'])} [{_fmt(lo)}, {_fmt(hi)}] "
            f"({cv['n_folds']} folds, {100 * cv['level']:.0f} % bootstrap interval; "
            f"{'survives' if cv['survives'] else 'does not survive'}), relative "
            f"{_fmt(100 * cv['relative_gain'] if cv.get('relative_gain') is not None else None)} %")


def _statistic_text(r) -> str:
    ev = r.evidence
    lr = ev.get("likelihood_ratio")
    if lr:
        stat = f"weighted LR test t = {lr['t']:.2f} (df {lr['df']:.0f})"
    elif r.effect == "crack_closure":
        stat = (f"{ev.get('n_criteria_met')} of {ev.get('n_testable')} curves with a toe, median "
                f"Delta BIC {_fmt(ev.get('median_delta_bic'))}, Fisher p {_fmt(ev.get('p_value'))}")
    elif "F" in ev:
        stat = f"F = {_fmt(ev.get('F'))}, p {_fmt(ev.get('p_value'))}"
    else:
        stat = r.reason
    hp = ev.get("holm_p_value")
    return stat + (f", Holm-adjusted p {_fmt(hp)}" if hp is not None else " (deterministic comparison)")


def finding_captions(d: Diagnosis) -> dict[str, str]:
    """The caption of each finding's figure: what is plotted, the test statistic, the gain."""
    out = {}
    for r in d.findings:
        e = _extension_for(d, r.effect)
        ext = f"extended ({', '.join(f'{k} {_fmt(v)}' for k, v in e['parameters'].items())})" if (
            e and e.get("parameters")) else "no extended model"
        out[r.effect] = (f"{r.effect}: measured vs simulated (base) vs {ext}. Test: "
                         f"{_statistic_text(r)}. Gain: {_gain_text(e)}.")
    return out


def answer_lines(d: Diagnosis) -> list[str]:
    """The answer first: what the simulation gets wrong, why, the fix and what it gains."""
    L = ["## Answer", ""]
    if not d.findings:
        tested = [r.effect for r in d.results if r.detected is False]
        nt = [r.effect for r in d.results if r.detected is None]
        L.append("The simulation shows none of the known deficiencies against these data"
                 + (f" (checked: {', '.join(tested)}" if tested else " (nothing could be checked")
                 + (f"; not testable: {', '.join(nt)})." if nt else ")."))
        return L
    for r in d.findings:
        e = _extension_for(d, r.effect)
        L.append(f"- **{r.effect}** — {r.reason}. Cause: {_cause_text(r)}. Fix: {_extension_text(r.effect, r)}. "
                 f"{_gain_text(e)}.")
    return L


def report_markdown(d: Diagnosis, figures: Sequence[str] = ()) -> str:
    """A readable report of a :class:`Diagnosis` (states the fidelity that produced it)."""
    L = [f"# Diagnosis of `{d.dataset}`", "",
         f"Produced by `rocklab diagnose` at **{d.fidelity}** fidelity with packing seeds "
         f"{d.seeds} ({len(d.seeds)} simulated replicates per test); material: "
         f"{d.material_source}. {d.n_simulated_tests} simulated lab tests"
         + (" (calibration included)" if d.calibration else "")
         + f", wall time {d.wall_s:.0f} s.", ""]
    if d.fidelity in ("tiny", "fast"):
        L += [f"> {d.fidelity} fidelity uses small specimens: the simulated seed-to-seed spread "
              "and curve shapes are those of that size, not of the lab specimen. Confirm findings "
              "at `standard` or `paper` fidelity.", ""]
    L = L[:2] + answer_lines(d) + [""] + L[2:]
    for n in d.notes:
        L += [f"- note: {n}"]
    L += ["", "## Findings", ""]
    if not d.findings:
        L += ["None: no tested effect was found (an empty list is a valid answer).", ""]
    for r in d.findings:
        ev = r.evidence
        L += [f"### {r.effect}", "", f"- where: {r.where}", f"- evidence: {r.reason}",
              f"- p-value {_fmt(ev.get('p_value'))}, Holm-adjusted {_fmt(ev.get('holm_p_value'))}",
              f"- effect size: {json.dumps(jsonable(ev.get('effect_size', {})))}",
              f"- accepted cause: {_cause_text(r)}",
              f"- extension: {_extension_text(r.effect, r)}", ""]
    L += ["## Checked and not found", ""]
    checked = [r for r in d.results if r.detected is False]
    L += [f"- **{r.effect}**: {r.reason}{_detectable_text(r)}" for r in checked] or ["(none)"]
    L += ["", "## Not testable with these data", ""]
    nt = [r for r in d.results if r.detected is None]
    L += [f"- **{r.effect}**: {r.reason}" for r in nt] or ["(none)"]
    L += ["", "## Measured vs simulated summary", "", "| quantity | measured | simulated mean | simulated sd |",
          "|---|---|---|---|"]
    sm = sim_summary(d.simulated)
    m = d.measured
    rows = [("UCS [MPa]", m.ucs.mean() if m.ucs.size else None, sm.get("ucs_mpa")),
            ("E [GPa]", m.young_gpa, sm.get("young_gpa")),
            ("TS [MPa]", m.ts.mean() if m.ts.size else None, sm.get("tensile_strength_mpa")),
            ("friction angle [deg]", m.friction_angle_deg, sm.get("friction_angle_deg"))]
    for name, mv, sv in rows:
        if mv is None and sv is None:
            continue
        L.append(f"| {name} | {_fmt(mv)} | {_fmt((sv or {}).get('mean'))} | {_fmt((sv or {}).get('std'))} |")
    if d.extensions:
        L += ["", "## Extensions (fitted, with the gain)", ""]
        for e in d.extensions:
            L += [f"### {e['effect']}", "", f"- parameters: {json.dumps(jsonable(e['parameters']))}",
                  f"- searched: {e.get('searched', '')}",
                  f"- on the data used to fit: {json.dumps(jsonable(e.get('fit', {})))}",
                  f"- held out: {json.dumps(jsonable(e.get('held_out')))}",
                  f"- **verdict: {e['verdict']}**", ""]
    captions = finding_captions(d)
    per = [f for f in figures if f.startswith("finding_")]
    if per:
        L += ["", "## One figure per finding", ""]
        for f in per:
            eff = f[len("finding_"):-len(".png")]
            L += [f"![{eff}]({f})", "", f"*{captions.get(eff, eff)}*", ""]
    rest = [f for f in figures if not f.startswith("finding_")]
    if rest:
        L += ["", "## Other figures", ""] + [f"- ![{f}]({f})" for f in rest]
    L += ["", "Statistics: nested F tests and Delta BIC (closure law vs line on the curve residual; "
          "quadratic vs line on the peak residual), F/Levene/Bartlett on pooled log strengths, "
          "range checks of UCS/TS, theta and the envelope intercept ratio against the model family's "
          "measured reach; see rocklab.analysis.diagnosis.effects.", ""]
    return "\n".join(L)


def write_finding_figures(d: Diagnosis, out: Path) -> list[Path]:
    """One figure per finding: measured vs simulated (base) vs extended, caption below it with
    the test statistic and the held-out gain (:func:`finding_captions`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after choosing the Agg backend

    files = []
    caps = finding_captions(d)
    m = d.measured
    for r in d.findings:
        sims = d.extended.get(r.effect, {})
        base, ext = d.simulated, sims.get("after")
        fig, ax = plt.subplots(figsize=(7.5, 5.2))
        if r.effect == "crack_closure" and m.ucs_curves:
            for i, (sid, e, s) in enumerate(m.ucs_curves):
                pe, ps = fx.pre_peak_part(e, s, 0.5)
                ax.plot(pe * 1e3, ps, "o", ms=2.5, color="C0", label="measured" if i == 0 else None)
            for sim, style, lab in ((base, "k--", "simulated (base)"), (ext, "C3-", "extended")):
                if sim is not None and sim.ucs_curves():
                    se, ss = fx.mean_curve(sim.ucs_curves())
                    pk = float(np.mean([np.max(s) for _, _, s in m.ucs_curves]))
                    k = pk / float(ss.max())
                    sel = ss * k <= 0.5 * pk
                    ax.plot(se[sel] * k * 1e3, ss[sel] * k, style, lw=1.6, label=lab)
            ax.set_xlabel("axial strain [10^-3]")
            ax.set_ylabel("axial stress [MPa] (0–50 % of peak)")
        elif (r.effect in ("envelope_curvature", "envelope_convexity", "strength_ratio")
              and m.sigma3.size):
            ax.plot(m.sigma3, m.sigma1, "o", color="C0", label="measured peaks")
            for sim, style, lab in ((base, "k--s", "simulated (base), seed mean"),
                                    (ext, "C3-^", "extended, seed mean")):
                if sim is None:
                    continue
                t3, t1 = sim.peaks()
                if t3.size:
                    lv = np.unique(t3)
                    ax.plot(lv, [t1[t3 == v].mean() for v in lv], style, ms=4, lw=1.2, label=lab)
            ax.set_xlabel("sigma3 [MPa]")
            ax.set_ylabel("sigma1 at peak [MPa]")
        elif r.effect == "strength_scatter":
            keys = [k for k in m.groups if len(m.groups[k]) >= 2]
            for i, k in enumerate(keys):
                mv = np.asarray(m.groups[k], float)
                ax.plot(np.full(mv.size, i - 0.2), mv / mv.mean(), "o", color="C0",
                        label="measured" if i == 0 else None)
                for sim, dx, mk, col, lab in ((base, 0.0, "x", "k", "simulated (base) seeds"),
                                              (ext, 0.2, "^", "C3", "extended seeds")):
                    if sim is not None and k in sim.groups():
                        sv = np.asarray(sim.groups()[k], float)
                        ax.plot(np.full(sv.size, i + dx), sv / sv.mean(), mk, color=col,
                                label=lab if i == 0 else None)
            ax.set_xticks(range(len(keys)), [f"{k[0]}\n{k[1]:g} MPa" for k in keys])
            ax.set_ylabel("strength / group mean")
        else:
            ax.text(0.5, 0.5, r.reason, ha="center", va="center", wrap=True, transform=ax.transAxes)
        ax.set_title(f"{r.effect} ({d.fidelity} fidelity)")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        fig.text(0.01, 0.01, caps[r.effect], fontsize=6.5, wrap=True, va="bottom")
        files.append(_save(fig, out / f"finding_{r.effect}.png", rect=(0, 0.14, 1, 1)))
    return files


def _save(fig, path: Path, rect=None) -> Path:
    """Lay ``fig`` out (within ``rect`` of the figure, default all of it), write it to ``path``
    (PNG, 110 dpi), close it; returns ``path``."""
    import matplotlib.pyplot as plt

    fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_figures(d: Diagnosis, out: Path) -> list[Path]:
    """Measured vs simulated curves, residuals vs strain, envelope, residuals vs confinement,
    replicate spread (each only when the data exist)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after choosing the Agg backend

    files = write_finding_figures(d, out)
    m, sim = d.measured, d.simulated
    sm = sim_summary(sim)
    pairs = [("UCS", m.ucs.mean() if m.ucs.size else None, sm.get("ucs_mpa")),
             ("E", m.young_gpa, sm.get("young_gpa")),
             ("TS", m.ts.mean() if m.ts.size else None, sm.get("tensile_strength_mpa")),
             ("theta", m.friction_angle_deg, sm.get("friction_angle_deg"))]
    pairs = [(n, a, b) for n, a, b in pairs if a and b]
    if pairs:
        fig, ax = plt.subplots(figsize=(5, 3.6))
        ax.bar(range(len(pairs)), [b["mean"] / a for _, a, b in pairs], color="C1")
        ax.axhline(1, color="k", lw=0.7)
        ax.set_xticks(range(len(pairs)), [n for n, _, _ in pairs])
        ax.set_ylabel("simulated mean / measured")
        ax.set_title(f"summary values ({d.fidelity} fidelity, {len(sim.seeds)} seeds)")
        files.append(_save(fig, out / "summary.png"))
    sc = sim.ucs_curves()
    if m.ucs_curves and sc:
        fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
        for sid, e, s in m.ucs_curves:
            ax[0].plot(e * 1e3, s, "-", lw=1.2, label=f"measured {sid}")
        for e, s in sc:
            ax[0].plot(e * 1e3, s, color="0.6", lw=0.7)
        se, ss = fx.mean_curve(sc)
        ax[0].plot(se * 1e3, ss, "k--", lw=1.5, label=f"simulated mean ({len(sc)} seeds)")
        ax[0].set_xlabel("axial strain [10^-3]")
        ax[0].set_ylabel("axial stress [MPa]")
        ax[0].legend(fontsize=7)
        ax[0].set_title(f"UCS curves ({d.fidelity} fidelity)")
        cc = next((r for r in d.results if r.effect == "crack_closure"), None)
        for sid, e, s in m.ucs_curves:
            r = fx.crack_closure_test(e, s, se, ss)
            if "residual_strain" in r.evidence:
                rs = np.asarray(r.evidence["residual_strain"])
                st = np.asarray(r.evidence["residual_stress_mpa"])
                pe, ps = fx.pre_peak_part(e, s, 0.5)
                env, idx = np.unique(np.maximum.accumulate(ps), return_index=True)
                eps_at = np.interp(st, env, pe[idx])
                ax[1].plot(eps_at * 1e3, (rs - np.polyval(np.polyfit(st, rs, 1), st)) * 1e6, ".-",
                           ms=3, label=sid)
        ax[1].axhline(0, color="k", lw=0.6)
        ax[1].set_xlabel("measured axial strain [10^-3]")
        ax[1].set_ylabel("strain residual minus its straight part [µε]")
        ax[1].set_title("residual vs strain (0–50 % peak)" + (f": {cc.detected}" if cc else ""))
        ax[1].legend(fontsize=7)
        files.append(_save(fig, out / "curves.png"))
    t3, t1 = sim.peaks()
    if m.sigma3.size and np.unique(m.sigma3).size >= 2:
        fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
        ax[0].plot(m.sigma3, m.sigma1, "o", label="measured peaks")
        if t3.size:
            ax[0].plot(t3, t1, "x", color="0.4", label="simulated peaks (seeds)")
        x = np.linspace(0, m.sigma3.max(), 100)
        mc = mohr_coulomb_fit(m.sigma3, m.sigma1)
        ax[0].plot(x, mc["intercept_mpa"] + mc["slope_k"] * x, "-", lw=1, label="MC fit (measured)")
        try:
            hb = hoek_brown_fit(m.sigma3, m.sigma1)
            ax[0].plot(x, x + hb["sigma_ci_mpa"] * np.sqrt(np.maximum(hb["m_i"] * x / hb["sigma_ci_mpa"] + 1, 0)),
                       "--", lw=1, label=f"HB fit (m_i {hb['m_i']:.1f})")
        except (ValueError, RuntimeError):
            pass
        ax[0].set_xlabel("sigma3 [MPa]")
        ax[0].set_ylabel("sigma1 at peak [MPa]")
        ax[0].legend(fontsize=7)
        ax[0].set_title("envelope")
        ev = next(r for r in d.results if r.effect == "envelope_curvature").evidence
        if "residual_mpa" in ev:
            ax[1].plot(m.sigma3, ev["residual_mpa"], "o")
            ax[1].axhline(0, color="k", lw=0.6)
        ax[1].set_xlabel("sigma3 [MPa]")
        ax[1].set_ylabel("measured - simulated sigma1 [MPa]")
        ax[1].set_title("residual vs confinement")
        files.append(_save(fig, out / "envelope.png"))
    sg = sim.groups()
    keys = [k for k in m.groups if len(m.groups[k]) >= 2]
    if keys:
        fig, ax = plt.subplots(figsize=(max(4, 1.6 * len(keys) + 2), 4))
        for i, k in enumerate(keys):
            mv = np.asarray(m.groups[k], float)
            ax.plot(np.full(mv.size, i - 0.12), mv / mv.mean(), "o", color="C0",
                    label="measured" if i == 0 else None)
            if k in sg:
                sv = np.asarray(sg[k], float)
                ax.plot(np.full(sv.size, i + 0.12), sv / sv.mean(), "x", color="C1",
                        label="simulated seeds" if i == 0 else None)
        ax.set_xticks(range(len(keys)), [f"{k[0]}\n{k[1]:g} MPa" for k in keys])
        ax.axhline(1, color="k", lw=0.5)
        ax.set_ylabel("value / group mean")
        ax.set_title("replicate spread")
        ax.legend(fontsize=7)
        files.append(_save(fig, out / "replicate_spread.png"))
    return files


def write_diagnosis(d: Diagnosis, out_dir: str | Path) -> list[Path]:
    """Write ``findings.json`` (:meth:`Diagnosis.to_json`), the figures and ``report.md`` into
    ``out_dir`` (created if missing); returns the files written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = [out / "findings.json"]
    (out / "findings.json").write_text(json.dumps(d.to_json(), indent=2))
    files += write_figures(d, out)
    (out / "report.md").write_text(report_markdown(d, [f.name for f in files[1:]]))
    files.append(out / "report.md")
    return files
