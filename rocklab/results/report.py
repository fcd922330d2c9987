"""One self-contained HTML page per result (``report.html``; Jinja2 template
``templates/report.html.j2``, shipped as package data).

:func:`write_report` takes a folder and tells its kind by what it holds:

* a run folder (``result.h5`` and/or ``summary.json`` of ``rocklab run``): the spec, the
  properties by name and unit, measured against simulated with the seed spread
  (``properties_sd``, ``packing_seeds``), each test's summary, checks and warnings, every
  figure of :func:`rocklab.results.figures.plot_run` as inline SVG, and the provenance;
* a calibration folder (``calibration.json``): the outcome, the convergence (worst error per
  evaluation by stage, the tolerance), measured against calibrated at the verification
  geometry with the 95 % interval of the seeds' mean (table and parity plot), the calibrated
  material with symbols, units and the plugin's descriptions (:mod:`rocklab.labels`), the
  sensitivities the surrogate learned (Sobol' indices, range effects, length-scales), the
  cost (lab tests by stage and fidelity, CPU-hours, wall), the reach notes and trade-off
  fronts, each family's outcome (figures: :func:`rocklab.results.figures.calibration_figures`);
* a diagnosis folder (``findings.json``): the findings, extensions, ``report.md`` and the
  diagnosis figures (PNG, inlined in SVG ``<image>`` elements);
* a study folder (``study.yaml``/``plan.json``): the study spec, runs by status, the tidy
  table (``results.csv``).

The page needs nothing but itself: no scripts, styles or images from elsewhere.
"""
from __future__ import annotations

import base64
import datetime as _dt
import io
import json
import math
import os
import re
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["write_report", "report_kind", "render_report", "ReportError"]

KINDS = {"run": "run", "calibration": "calibration", "diagnosis": "diagnosis",
         "study": "study"}

_CAPTIONS = {
    "stress_strain": "Axial stress against strain; for a UCS test with the lateral and "
                     "volumetric strain (2D: εv = εa + εl), where E and ν are read, the peak, "
                     "and the crack-initiation (CI) and crack-damage (CD) thresholds.",
    "load_displacement": "Brazilian test: load P per unit thickness against diametral "
                         "displacement, the peak marked with σt = 2P/(πDt).",
    "cracks": "Cumulative tensile and shear cracks (broken bonds) against axial strain.",
    "failure": "Failure pattern at the last frame: cracks drawn across the bond (through the "
               "contact point, perpendicular to the line of centres, of the bond's width).",
    "failure_frames": "Cracks at frames before, at and after the peak.",
    "rose": "Rose diagram of crack-plane orientations (0° horizontal, 90° axial).",
    "envelope": "Peak strength σ1 against confinement σ3 with the UCS and the Mohr–Coulomb line.",
    "mohr": "Mohr circles at peak in the τ–σ plane with τ = C + σ tan θ.",
}


class ReportError(ValueError):
    """The folder is none of the kinds a report is written for."""


def report_kind(path: str | os.PathLike) -> str:
    """``run``, ``calibration``, ``diagnosis`` or ``study`` for a folder (or a file in it)."""
    p = Path(path)
    folder = p.parent if p.is_file() else p
    if not folder.is_dir():
        raise ReportError(f"{path}: no such folder")
    if (folder / "result.h5").is_file() or (folder / "summary.json").is_file():
        return "run"
    if (folder / "calibration.json").is_file():
        return "calibration"
    if (folder / "findings.json").is_file():
        return "diagnosis"
    if (folder / "study.yaml").is_file() or (folder / "plan.json").is_file():
        return "study"
    raise ReportError(f"{folder}: not a run (result.h5, summary.json), calibration "
                      "(calibration.json), diagnosis (findings.json) or study (study.yaml, "
                      "plan.json) folder")


# ---------------------------------------------------------------------------------------------
# formatting


def _fmt(v: Any) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            return "–"
        if v != 0 and v.is_integer() and abs(v) < 1e9:
            return str(int(v))
        return f"{v:.4g}"
    if isinstance(v, (list, tuple)):
        return ", ".join(_fmt(x) for x in v)
    if isinstance(v, dict):
        return json.dumps(v, default=str)
    return str(v)


def _unit(key: str) -> str:
    from rocklab.results.store import unit_of

    u = unit_of(key)
    return "–" if u == "1" else u


def _num(v):
    try:
        import numpy as np

        if isinstance(v, np.generic):
            return v.item()
    except ImportError:  # pragma: no cover
        pass
    return v


def _table(columns, rows, title: str | None = None) -> dict:
    return {"title": title, "columns": list(columns),
            "rows": [[_num(v) for v in r] for r in rows]}


def _kv_table(d: dict, title: str | None = None, units: bool = True) -> dict:
    if units:
        return _table(("quantity", "value", "unit"),
                      [(k, v, _unit(k)) for k, v in d.items()], title)
    return _table(("key", "value"), list(d.items()), title)


def _section(sid: str, title: str, **kw) -> dict:
    return {"id": sid, "title": title, "text": kw.get("text"), "tables": kw.get("tables", []),
            "warnings": kw.get("warnings", []), "pre": kw.get("pre", []),
            "figures": kw.get("figures", [])}


def _yaml(obj) -> str:
    try:
        from rocklab.spec.loader import dump_yaml

        return dump_yaml(obj)
    except Exception:  # any dump problem: JSON is as readable
        return json.dumps(obj, indent=2, default=str)


_SVG_START = re.compile(r"<svg\b", re.I)


def _inline_svg(text: str) -> str:
    """An SVG document as an element to inline: no XML declaration or DOCTYPE."""
    m = _SVG_START.search(text)
    return text[m.start():] if m else text


def _png_as_svg(path: Path) -> str:
    """A PNG inlined as an SVG ``<image>`` (its pixel size as the viewBox)."""
    import struct

    data = path.read_bytes()
    w, h = struct.unpack(">II", data[16:24]) if data[:8] == b"\x89PNG\r\n\x1a\n" else (800, 600)
    b64 = base64.b64encode(data).decode("ascii")
    return (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {h}" width="{w}" '
            f'height="{h}" role="img"><image width="{w}" height="{h}" '
            f'href="data:image/png;base64,{b64}"/></svg>')


def _caption(stem: str) -> str:
    for suffix in sorted(_CAPTIONS, key=len, reverse=True):
        if stem.endswith("_" + suffix):
            return f"{stem}: {_CAPTIONS[suffix]}"
    return stem


def _run_figures(run, measured: dict | None) -> list[dict]:
    import matplotlib

    from rocklab.results.figures import plot_run

    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "rocklab"}), \
            tempfile.TemporaryDirectory() as tmp:
        # the last frame's failure pattern is the last panel of the failure_frames figure
        files = plot_run(run, tmp, formats=("svg",), measured=measured, exclude=("failure",))
        return [{"name": p.stem, "caption": _caption(p.stem),
                 "svg": _inline_svg(p.read_text(encoding="utf-8"))} for p in files]


# ---------------------------------------------------------------------------------------------
# the kinds


def _read_json(path: Path):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ReportError(f"{path}: not readable JSON ({exc})") from None


def _run_context(folder: Path) -> dict:
    from rocklab.results.store import read_run

    h5 = folder / "result.h5"
    summary = _read_json(folder / "summary.json") if (folder / "summary.json").is_file() else None
    run = None
    if h5.is_file():
        try:
            run = read_run(h5)
        except Exception as exc:  # a damaged file: report what summary.json says
            if summary is None:
                raise ReportError(f"{h5}: not a readable rocklab result ({exc})") from None
    if summary is None:
        from rocklab.results.store import summary_json

        summary = summary_json(run)
    sections = []
    spec = run.spec_resolved if run is not None else None
    name = (spec or {}).get("name") or folder.name
    props = summary.get("properties") or {}
    sd = summary.get("properties_sd") or {}
    seeds = ((spec or {}).get("run") or {}).get("packing_seeds")
    prop_rows = [(k, v, sd.get(k), _unit(k)) for k, v in props.items()]
    tables = [_table(("property", "simulated", "seed sd", "unit"), prop_rows,
                     "simulated properties" + (f" (mean over packing seeds {seeds})"
                                               if seeds else ""))]
    comp = summary.get("comparison") or []
    if comp:
        rows = []
        for r in comp:
            rows.append((r.get("property"), r.get("measured"), r.get("simulated"),
                         r.get("simulated_sd"), r.get("error_percent"), _unit(str(r.get("property")))))
        tables.append(_table(("property", "measured", "simulated", "seed sd", "error %", "unit"),
                             rows, "measured against simulated"))
    sections.append(_section("properties", "Properties", tables=tables))
    for k, t in enumerate(summary.get("tests") or []):
        tabs = [_kv_table(t.get("summary") or {}, "summary")]
        if t.get("checks"):
            tabs.append(_kv_table(t["checks"], "quasi-static checks"))
        tabs.append(_kv_table({k2: v for k2, v in (t.get("params") or {}).items()
                               if k2 != "plugin"}, "parameters", units=False))
        extra = ""
        if run is not None and k < len(run.tests) and run.tests[k].test in ("ucs",):
            from rocklab.results.derived import stress_thresholds

            th = stress_thresholds(run.tests[k])
            tabs.insert(1, _kv_table(
                {"ci_mpa": th["ci_mpa"], "ci_over_peak": th["ci_over_peak"],
                 "cd_mpa": th["cd_mpa"], "cd_over_peak": th["cd_over_peak"]},
                "stress thresholds (CI: crack count departs from zero; CD: reversal of the "
                "volumetric strain, Martin & Chandler 1994)"))
        sections.append(_section(
            f"test-{k}", f"Test {k}: {t.get('test')} ({_fmt(t.get('steps'))} steps, "
                         f"{_fmt(t.get('wall_s'))} s)", text=extra or None, tables=tabs,
            warnings=list(t.get("warnings") or [])))
    if run is not None:
        measured = {r["property"]: r["measured"] for r in comp
                    if isinstance(r, dict) and r.get("measured") is not None} or None
        sections.append(_section("figures", "Figures", figures=_run_figures(run, measured)))
        sections.append(_section("spec", "Spec (resolved, exactly what ran)",
                                 pre=[{"title": None, "text": _yaml(spec)}]))
    prov = summary.get("provenance") or (run.provenance if run is not None else {})
    sections.append(_section("provenance", "Provenance", tables=[_kv_table(
        {"spec_hash": summary.get("spec_hash"), "seed": summary.get("seed"),
         **{k: v for k, v in prov.items() if not isinstance(v, (list, dict))}},
        units=False)], pre=[{"title": "full provenance",
                             "text": json.dumps(prov, indent=2, default=str)}]))
    return {"title": f"rocklab run: {name}", "status": summary.get("status"),
            "error": summary.get("error"), "sections": sections}


def _figure_svg(fig) -> str:
    """A matplotlib Figure as an inline SVG element (text kept as text, stable ids)."""
    import matplotlib

    buf = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "rocklab"}):
        fig.savefig(buf, format="svg")
    return _inline_svg(buf.getvalue())


_CAL_CAPTIONS = {
    "convergence": "Worst error over the deciding targets of every evaluation, in the order "
                   "made, by stage: the space-filling design and the batches at the search "
                   "fidelity (their error after the exact scalings of the moduli and "
                   "strengths, which the surrogate aims at), the surrogate's optimum and the "
                   "verifications as run; the line is the best so far, dashed the tolerance. "
                   "An x at the top: an implausible result (not used).",
    "parity": "Simulated against measured. Left: each property in its own unit, on log axes, "
              "with the identity and the tolerance band. Right: the error of the mean, "
              "100 (simulated / measured - 1) %, with the 95 % interval of the seeds' mean "
              "(1.96 standard errors), linear within twice the tolerance and logarithmic "
              "beyond; hollow: the "
              "search optimum at the search geometry (its difference to the verification is "
              "the multi-fidelity offset); grey: out of reach, not deciding.",
    "sensitivity": "Sobol' first-order indices of the surrogate's mean over the searched box: "
                   "the share of each dimensionless response's variance that one parameter "
                   "explains alone (the tables above give the total indices, the effect "
                   "across each range and the fitted length-scales).",
    "tradeoff": "Trade-off front of each missed target: where no other target's error can "
                "fall without this one's rising, as the surrogate predicts it.",
}


def _hms(seconds) -> str:
    if not isinstance(seconds, (int, float)) or not math.isfinite(seconds):
        return "–"
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


def _param_description(model: str | None, name: str) -> str:
    """The plugin's own description of a material field ("" when unknown)."""
    try:
        from rocklab import plugins

        info = plugins.contact_models.get(model).Params.model_fields.get(name)
        return (info.description or "") if info is not None else ""
    except Exception:  # an uninstalled plugin: the name, symbol and unit say enough
        return ""


def _calibration_context(folder: Path) -> dict:
    from rocklab.labels import label, symbol, unit
    from rocklab.results.figures import RESPONSE_LABELS, calibration_figures

    doc = _read_json(folder / "calibration.json")
    comp = doc.get("comparison") or []
    spread = doc.get("seed_spread") or {}
    tol = doc.get("tolerance_percent")
    tol_v = float(tol) if isinstance(tol, (int, float)) else 5.0
    ver = doc.get("verification") or {}
    cost = doc.get("cost") or {}
    sens = doc.get("sensitivities") or {}
    fams = doc.get("families") or {}
    model = doc.get("model")
    figs = {name: {"name": f"calibration_{name}", "caption": _CAL_CAPTIONS.get(name, name),
                   "svg": _figure_svg(fig)} for name, fig in calibration_figures(doc)}

    deciding = [r for r in comp if r.get("decides", True)
                and isinstance(r.get("error_percent"), (int, float))]
    worst = max((abs(r["error_percent"]) for r in deciding), default=None)
    geometry = ver.get("geometry")
    sizes = ver.get("geometry_mm") or {}
    size_text = (f"{_fmt(sizes.get('rect_width_mm'))} x {_fmt(sizes.get('rect_length_mm'))} mm "
                 f"rectangles, {_fmt(sizes.get('disk_diameter_mm'))} mm disks") if sizes else None
    outcome = {"dataset": doc.get("dataset"), "model": model, "converged": doc.get("converged"),
               "tolerance [%]": tol if tol is not None else "5 (not recorded; the default)",
               "worst deciding error [%]": worst, "search fidelity": doc.get("fidelity"),
               "verified at": f"{geometry} ({size_text})" if geometry else "not verified",
               "verification seeds": ver.get("seeds") or doc.get("seeds"),
               "lab tests": cost.get("n_lab_tests", doc.get("n_simulated_tests")),
               "CPU-hours": cost.get("cpu_hours"), "wall": _hms(cost.get("wall_s"))}
    text = (f"{'Converged' if doc.get('converged') else 'Not converged'}: the worst error over "
            f"the deciding targets is {_fmt(worst)} % against a tolerance of {_fmt(tol_v)} % "
            f"(the tolerance holds when every deciding target's error plus 1.96 standard "
            f"errors of its mean lies within it).")
    sections = [_section("outcome", "Outcome", text=text,
                         tables=[_kv_table(outcome, units=False)])]

    sections.append(_section(
        "convergence", "Convergence", figures=[figs["convergence"]] if "convergence" in figs
        else [], text=None if "convergence" in figs else "calibration.json holds no "
                                                         "evaluations."))

    rows = ver.get("comparison") or []
    decides = {r.get("property"): r.get("decides", True) for r in comp}
    tables = []
    if rows:
        tables.append(_table(
            ("property", "measured", "simulated", "seed sd", "seed se", "95 % interval ±",
             "error %", "deciding", "unit"),
            [(label(str(r.get("property"))), r.get("measured"), r.get("simulated"),
              r.get("seed_std"), r.get("seed_se"),
              1.96 * r["seed_se"] if isinstance(r.get("seed_se"), (int, float)) else None,
              r.get("error_percent"), decides.get(r.get("property"), True),
              unit(str(r.get("property")))) for r in rows],
            f"at the verification geometry ({geometry}; {len(ver.get('seeds') or [])} packing "
            f"seeds; signed error)"))
    else:
        tables.append(_table(
            ("property", "measured", "simulated", "seed sd", "error %", "deciding", "unit"),
            [(r.get("property"), r.get("measured"), r.get("simulated"),
              r.get("seed_std", spread.get(r.get("property"))), r.get("error_percent"),
              r.get("decides"), _unit(str(r.get("property")))) for r in comp]))
    sections.append(_section("comparison", "Measured against calibrated", tables=tables,
                             figures=[figs["parity"]] if "parity" in figs else []))

    params = doc.get("final_params") or {}
    on_bounds = (fams.get(model) or {}).get("on_bounds") or {}
    searched = {p["name"]: p for p in sens.get("parameters") or []}
    mat_rows = []
    for k, v in params.items():
        sp = searched.get(k)
        rng = f"{_fmt(sp['range'][0])}–{_fmt(sp['range'][1])}" + (
            f" (ratio to {sp['ratio_to']})" if sp.get("ratio_to") else "") if sp else ""
        mat_rows.append((k, symbol(k), v, unit(k) or _unit(k), _param_description(model, k),
                         rng, "on bound " + _fmt(on_bounds[k][1:]) if k in on_bounds else ""))
    tables = [_table(("parameter", "symbol", "value", "unit", "meaning", "searched range",
                      "note"), mat_rows, f"contact model {model}")]
    genesis = doc.get("genesis") or {}
    if genesis:
        tables.append(_table(("genesis option", "symbol", "value", "unit", "searched range"), [
            (k, symbol(k), v, unit(k) or _unit(k),
             f"{_fmt(searched[k]['range'][0])}–{_fmt(searched[k]['range'][1])}"
             if k in searched else "") for k, v in genesis.items()],
            "specimen genesis (every specimen made so)"))
    pre = []
    if (folder / "material.yaml").is_file():
        pre.append({"title": "material.yaml (a run spec: rocklab run material.yaml)",
                    "text": (folder / "material.yaml").read_text(encoding="utf-8")})
    sections.append(_section("material", "Calibrated material", tables=tables, pre=pre))

    if sens.get("responses"):
        names = [p["name"] for p in sens.get("parameters") or []]
        resp = sens["responses"]
        heads = [symbol(n) for n in names]

        def index(v):  # an estimate: Monte-Carlo error can put it just below 0
            return round(min(max(float(v), 0.0), 1.0), 3) if isinstance(v, (int, float)) \
                else None

        s_rows = [(RESPONSE_LABELS.get(k, k), *[
            f"{_fmt(index(r['first_order'].get(n)))} ({_fmt(index(r['total'].get(n)))})"
            for n in names]) for k, r in resp.items()]
        e_rows = [(RESPONSE_LABELS.get(k, k), *[r["range_effect"].get(n) for n in names])
                  for k, r in resp.items()]
        l_rows = [(RESPONSE_LABELS.get(k, k), *[r["length_scale"].get(n) for n in names],
                   r.get("noise_sd"), r.get("n_points")) for k, r in resp.items()]
        opt = ", ".join(f"{symbol(k)} {_fmt(v)}" for k, v in (sens.get("optimum") or {}).items())
        sections.append(_section(
            "sensitivities", "Sensitivities the surrogate learned",
            text=f"{sens.get('method', '')}.",
            tables=[_table(("response", *heads), s_rows,
                           "Sobol' first-order index (total index)"),
                    _table(("response", *heads), e_rows,
                           f"range effect: the mean's change across each range, the others "
                           f"at the optimum ({opt}), in the response's unit"),
                    _table(("response", *heads, "noise sd", "points fitted"), l_rows,
                           "fitted length-scales (unit cube; 20 is the bound: flat) and "
                           "white-noise sd (response unit: the packing-seed scatter)")],
            figures=[figs["sensitivity"]] if "sensitivity" in figs else []))
    else:
        sections.append(_section(
            "sensitivities", "Sensitivities the surrogate learned",
            text="Not recorded: the Newton search fits no surrogate, or calibration.json was "
                 "written before rocklab recorded them."))

    if cost:
        rows = [(r.get("family", model), r.get("stage"), r.get("fidelity"),
                 r.get("n_evaluations"), r.get("n_lab_tests"), r.get("cpu_s"))
                for r in cost.get("rows") or []]
        totals = {"lab tests": cost.get("n_lab_tests"), "CPU-seconds": cost.get("cpu_s"),
                  "CPU-hours": cost.get("cpu_hours"), "wall [s]": cost.get("wall_s"),
                  "wall": _hms(cost.get("wall_s")), "workers": cost.get("workers"),
                  "seed programmes' wall in the workers [s]": cost.get("programme_wall_s"),
                  "CPU-seconds the workers' processes spent (this invocation)":
                      cost.get("process_cpu_s")}
        sections.append(_section(
            "cost", "Cost", text="CPU time is the sum of the lab tests' own wall times (each "
                                 "runs on one core); a lab test read back on a resume counts "
                                 "the time it took when it ran. On a host shared with other "
                                 "jobs the processes' own CPU time is less. Wall: the whole "
                                 "command.",
            tables=[_kv_table(totals, units=False),
                    _table(("family", "stage", "fidelity", "evaluations", "lab tests",
                            "CPU-seconds"), rows, "by stage and fidelity")]))
    else:
        sections.append(_section("cost", "Cost", text=(
            f"Not recorded (calibration.json written before rocklab recorded it); "
            f"{_fmt(doc.get('n_simulated_tests'))} simulated lab tests.")))

    reach = doc.get("reachability") or []
    unreachable = (fams.get(model) or {}).get("unreachable") or []
    tables, warns = [], []
    if reach:
        tables.append(_table(("target", "value", "reached", "reachable", "why"), [
            (n.get("target"), n.get("value"), n.get("reach_range") or n.get("design_range"),
             n.get("reachable"), n.get("why")) for n in reach], "what the design reached"))
    if unreachable:
        warns.append("out of reach, not deciding: " + ", ".join(label(k) for k in unreachable))
    fronts = {k: v for k, v in (doc.get("tradeoff") or {}).items() if v}
    for target, front in fronts.items():
        keys = list((front[0].get("point") or {}).keys())
        tables.append(_table(
            ("own error %", "others' worst %", *[symbol(k) for k in keys]),
            [(p.get("target_error_percent"), p.get("others_worst_percent"),
              *[(p.get("point") or {}).get(k) for k in keys]) for p in front],
            f"trade-off front of {label(target)}"))
    sections.append(_section(
        "reach", "Reach and trade-offs", tables=tables, warnings=warns,
        figures=[figs["tradeoff"]] if "tradeoff" in figs else [],
        text=None if (tables or warns) else "Every target decided; no trade-off was needed."))

    if fams:
        # --model auto: each family's prospect after the design, and which one went on
        choice = {r.get("model"): r for r in doc.get("model_choice") or []}

        def prospect(n):
            v = choice.get(n, {}).get("predicted_worst_percent")
            return f"{v:.1f}" if isinstance(v, (int, float)) else "–"

        sections.append(_section("families", "Contact-model families", tables=[_table(
            ("family", "predicted worst error after the design %", "went on", "converged",
             "simulated tests", "verified at", "unreachable"),
            [(n, prospect(n), "no (design only)" if f.get("stopped_after") == "design"
              else "yes", f.get("converged"), f.get("n_simulated_tests"), f.get("verified_at"),
              f.get("unreachable")) for n, f in fams.items()])]))
    sections.append(_section("provenance", "Provenance", pre=[{"title": None, "text": json.dumps(
        {k: doc.get(k) for k in ("dataset", "targets", "genesis", "tolerance_percent",
                                 "reachability")}, indent=2, default=str)}]))
    return {"title": f"rocklab calibration: {Path(str(doc.get('dataset', folder))).name}",
            "status": "complete" if doc.get("converged") else "incomplete",
            "error": None if doc.get("converged") else "did not converge within tolerance",
            "sections": sections}


def _diagnosis_context(folder: Path) -> dict:
    doc = _read_json(folder / "findings.json")
    results = doc.get("results") or doc.get("findings") or []
    rows = []
    for r in results if isinstance(results, list) else []:
        if isinstance(r, dict):
            det = r.get("detected")
            rows.append((r.get("effect"), {True: "FOUND", False: "not found"}.get(det, "not testable"),
                         r.get("reason")))
    sections = [_section("findings", "Findings", tables=[_table(("effect", "result", "reason"),
                                                                 rows)])]
    ext = doc.get("extensions") or []
    if ext:
        sections.append(_section("extensions", "Extensions", tables=[_table(
            ("effect", "parameters", "verdict"),
            [(e.get("effect"), e.get("parameters"), e.get("verdict")) for e in ext
             if isinstance(e, dict)])]))
    figs = [{"name": p.stem, "caption": p.stem.replace("_", " "), "svg": _png_as_svg(p)}
            for p in sorted(folder.glob("*.png"))]
    figs += [{"name": p.stem, "caption": p.stem.replace("_", " "),
              "svg": _inline_svg(p.read_text(encoding="utf-8"))} for p in sorted(folder.glob("*.svg"))]
    if figs:
        sections.append(_section("figures", "Figures", figures=figs))
    if (folder / "report.md").is_file():
        sections.append(_section("report", "report.md", pre=[
            {"title": None, "text": (folder / "report.md").read_text(encoding="utf-8")}]))
    rest = {k: v for k, v in doc.items() if k not in ("results", "findings", "extensions")}
    sections.append(_section("provenance", "Provenance and inputs", pre=[
        {"title": None, "text": json.dumps(rest, indent=2, default=str)[:200000]}]))
    return {"title": f"rocklab diagnosis: {doc.get('dataset', folder.name)}", "status": None,
            "error": None, "sections": sections}


def _study_context(folder: Path) -> dict:
    sections = []
    runs = sorted((folder / "runs").glob("*.json")) if (folder / "runs").is_dir() else []
    status: dict[str, int] = {}
    for p in runs:
        try:
            st = str(json.loads(p.read_text(encoding="utf-8")).get("status", "?"))
        except (OSError, ValueError):
            st = "unreadable"
        status[st] = status.get(st, 0) + 1
    planned = None
    if (folder / "plan.json").is_file():
        plan = _read_json(folder / "plan.json")
        planned = len(plan.get("runs", plan) if isinstance(plan, dict) else plan)
    sections.append(_section("runs", "Runs", tables=[_kv_table(
        {"planned": planned, "finished": len(runs), **{f"status {k}": v for k, v in status.items()}},
        units=False)]))
    csv = folder / "results.csv"
    if csv.is_file():
        import pandas as pd

        df = pd.read_csv(csv)
        shown = df.head(200)
        sections.append(_section(
            "results", f"results.csv ({len(df)} rows{', first 200 shown' if len(df) > 200 else ''})",
            tables=[_table(list(shown.columns), shown.itertuples(index=False, name=None))]))
    if (folder / "study.yaml").is_file():
        sections.append(_section("spec", "study.yaml", pre=[
            {"title": None, "text": (folder / "study.yaml").read_text(encoding="utf-8")}]))
    return {"title": f"rocklab study: {folder.name}", "status": None, "error": None,
            "sections": sections}


_BUILDERS = {"run": _run_context, "calibration": _calibration_context,
             "diagnosis": _diagnosis_context, "study": _study_context}
_LABELS = {"run": "run", "calibration": "calibration", "diagnosis": "diagnosis",
           "study": "study"}


def render_report(path: str | os.PathLike) -> str:
    """The HTML page of the folder ``path`` (see the module docstring)."""
    from jinja2 import Environment, PackageLoader, select_autoescape

    import rocklab

    p = Path(path)
    folder = p.parent if p.is_file() else p
    kind = report_kind(folder)
    ctx = _BUILDERS[kind](folder)
    env = Environment(loader=PackageLoader("rocklab.results", "templates"),
                      autoescape=select_autoescape(["html", "j2"]), trim_blocks=True,
                      lstrip_blocks=True)
    env.filters["fmt"] = _fmt
    generator = f"rocklab {getattr(rocklab, '__version__', '')}".strip()
    return env.get_template("report.html.j2").render(
        kind_label=_LABELS[kind], source=str(folder), generator=generator,
        written=_dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"), **ctx)


def write_report(path: str | os.PathLike, out: str | os.PathLike | None = None) -> Path:
    """Write ``report.html`` into the folder ``path`` (or to ``out``: a file, or a folder that
    gets ``report.html``); returns the path written (atomically: temporary file + rename)."""
    p = Path(path)
    folder = p.parent if p.is_file() else p
    html = render_report(folder)
    target = Path(out) if out is not None else folder / "report.html"
    if target.is_dir() or (out is not None and str(out).endswith(os.sep)):
        target = target / "report.html"
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    tmp.write_text(html, encoding="utf-8")
    os.replace(tmp, target)
    return target
