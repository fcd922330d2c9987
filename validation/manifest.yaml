# Every committed validation report, what it is made from, and how to re-make it (issue 15).
#
#   rocklab validate all --render-only      # re-render every `rendered` entry and compare (CI)
#   rocklab validate all --size ci          # ... and run the fresh checks of the CI size
#   rocklab validate all --only NAME [--only NAME ...] [--json summary.json]
#
# One entry per report. Paths are relative to the repository root, and so are the commands,
# which run with the root as working folder (`python` is the interpreter running rocklab,
# `rocklab` is `python -m rocklab.cli`; the scripts are modules of the `validation` and
# `benchmarks` packages, `python -m validation.<folder>.<script>`). The check re-renders in the
# repository itself and ALWAYS puts the committed bytes of `outputs` and `also_writes` back
# afterwards.
#
# Fields:
#   name         unique; what `--only` selects
#   status       rendered   -- `render` re-makes `outputs` from `raw` alone, byte for byte
#                              (tests/validation/test_validate_all.py checks it on every commit)
#                fresh_only -- no render from a raw file: only `fresh` (a new computation)
#                              re-makes it
#                prose      -- a guide with no measured figure: `validate all` fails if the text
#                              (outside code) holds a number with a unit of a measurement or a
#                              percentage, except the design values listed in `allow`
#                no_raw     -- no committed raw file behind it; `reason` says why. Listed and
#                              counted by `validate all` (exit code 0), never silently skipped
#   outputs      the committed report files the entry answers for (compared)
#   raw          the committed raw files / folders they are made from (not changed)
#   render       the command that re-writes `outputs` from `raw` without new computation
#   also_writes  files the render writes as well (figures): restored, not compared (matplotlib
#                SVGs carry a date and random ids)
#   mode         exact (default) or embedded: the render prints tables to stdout and each of
#                their blank-line separated blocks must appear verbatim in the first output
#                (the rest of which is prose)
#   volatile     regular expressions whose matches are masked on both sides before comparing:
#                only the commit a render ran on, which a render from the same raw file cannot
#                reproduce
#   json_rtol    JSON outputs also pass when every number agrees within this relative tolerance
#                (last-digit noise of the linear-algebra library); text outputs never do
#   fresh        {ci|full: {command, cost}}: recomputes the raw file; `{out}` is a temporary
#                folder. Run by `validate all --size SIZE` only where `tolerance` is given (the
#                command itself compares with the committed raw file and exits 1 outside it);
#                otherwise documentation of how to recompute, and what it costs
#   tolerance    what the fresh command compares, within what
#   requires     programs the fresh command needs on PATH ($VAR:default: the variable's value,
#                else the default); missing: SKIP, listed (ERROR when $CI is set)
#   timeout_s    per command (default 900)
#   allow        prose: the figures the text may state (design values, goals)
entries:

# ---------------------------------------------------------------------------- calibration
- name: main_job_steps
  status: rendered
  outputs: [validation/calibration/barun_main_job/steps.md]
  raw: [validation/calibration/barun_main_job/steps]
  render: python -m validation.calibration.barun_main_job.steps report
  notes: >-
    A new step is recomputed by `rocklab run steps/STEP.yaml --out RUN_DIR` (one programme at the
    paper's geometry, about 35 min on 2 cores) and kept by
    `python -m validation.calibration.barun_main_job.steps extract STEP RUN_DIR steps/STEP.yaml`;
    nothing is compared automatically.

- name: reach_map
  status: rendered
  outputs: [validation/calibration/reach_map.md, validation/calibration/reach_map.json]
  raw: [validation/calibration/barun_fast/calibration.json,
        validation/calibration/barun_fast_genesis3/calibration.json,
        validation/calibration/barun_fast_trust_region/calibration.json,
        validation/calibration/barun_flat_joint_gap05/calibration.json,
        validation/calibration/barun_auto/calibration.json,
        rocklab/data/reach]
  render: python -m validation.calibration.reach_map --tolerance 8.4
  also_writes: [validation/calibration/reach_map.png, validation/calibration/reach_map.svg]
  volatile: ['\(commit [0-9a-f]{7,40}\)', '"commit": "[0-9a-f]{7,40}"']

- name: calibration_runs
  status: fresh_only
  outputs: [validation/calibration/barun_fast/calibration.json,
            validation/calibration/barun_fast_genesis3/calibration.json,
            validation/calibration/barun_fast_trust_region/calibration.json,
            validation/calibration/barun_flat_joint_gap05/calibration.json,
            validation/calibration/barun_flat_joint_gap05/evaluations_recovered.json,
            validation/calibration/barun_main_job/summary.json]
  raw: [validation/calibration/start_barun_fast.yaml,
        validation/calibration/start_barun_flat_joint.yaml,
        validation/calibration/start_barun_flat_joint_gap05.yaml,
        validation/calibration/start_barun_gap05.yaml]
  fresh:
    full:
      command: "rocklab calibrate rocklab/data/datasets/barun_dolomite --start validation/calibration/start_barun_fast.yaml --out {out}"
      cost: "30 min to several hours per calibration on 2 cores; each run's options, iterations and wall time are in its .log beside it"
  notes: >-
    The raw results of `rocklab calibrate` (and the main job's `rocklab run` summary); their
    figures are quoted in validation/calibration/README.md. evaluations_recovered.json was
    recovered from barun_flat_joint_gap05.log after an interrupted run.

- name: barun_auto
  status: fresh_only
  outputs: [validation/calibration/barun_auto/calibration.json]
  # labtests/: one JSON record per finished lab test (rocklab calibrate --resume reads them)
  raw: [rocklab/data/datasets/barun_dolomite/dataset.yaml,
        validation/calibration/barun_auto/labtests]
  fresh:
    full:
      command: "rocklab calibrate rocklab/data/datasets/barun_dolomite --out {out} --model auto --fidelity tiny --verify dataset --workers 2"
      cost: "about 30 min for the searches and the bridge, 1.1-1.4 h per paper-geometry verification of 8 seeds on 2 workers; 8.8 CPU-hours to the committed record (NOTES.md)"
  notes: >-
    The unattended Barun calibration (issue 28 item 5), through its third verification (the
    default two corrections); NOTES.md says how it was run and how to continue it.

- name: barun_auto_brazilian_first_peak
  status: fresh_only
  outputs: [validation/calibration/barun_auto/brazilian_first_peak.json]
  raw: [validation/calibration/barun_auto/labtests]
  fresh:
    full:
      command: "python -m validation.calibration.brazilian_first_peak validation/calibration/barun_auto/labtests --json {out}/brazilian_first_peak.json"
      cost: "about 25 s of one core per stored paper-geometry Brazilian (24: 10 min)"
  notes: >-
    The stored Brazilian tests of the Barun calibration run again with their curves: the
    reported TS (the curve's maximum) against the first peak, where the disk split.

- name: barun_auto_notes
  status: no_raw
  outputs: [validation/calibration/barun_auto/NOTES.md]
  reason: "a run notebook: each figure is read from the progress log of the invocation it names (barun_auto/invocations/*.log) or from calibration.json beside it; no script renders it"
  notes: >-
    The unattended Barun calibration (issue 28 item 5): its command, its invocations (the
    progress logs in barun_auto/invocations/) and what its paper-geometry verification costs.

- name: twins_pb_gap03_measured
  status: fresh_only
  outputs: [validation/calibration/twins/pb_gap03/measured.json,
            validation/calibration/twins/pb_gap03/dataset.yaml]
  raw: [validation/calibration/twins/twins.py]
  fresh:
    full:
      command: "python -m validation.calibration.twins.twins measure pb_gap03"
      cost: "about 10 min on one core: the twin's lab programme at fast fidelity on three packing seeds"
  notes: >-
    The twin rock's "measured" data (issue 28 item 7): a hidden parallel-bond material's lab
    programme; its calibration's progress log (interrupted) is beside it, NOTES.md says what it
    shows. twins.md is rendered from a finished calibration.json.

- name: twins_fj_gap04_measured
  status: fresh_only
  outputs: [validation/calibration/twins/fj_gap04/measured.json,
            validation/calibration/twins/fj_gap04/dataset.yaml]
  raw: [validation/calibration/twins/twins.py]
  fresh:
    full:
      command: "python -m validation.calibration.twins.twins measure fj_gap04"
      cost: "about 45 min on one core of a loaded host: the flat-jointed twin's lab programme at fast fidelity on three packing seeds"
  notes: >-
    The flat-jointed twin rock's "measured" data (issue 28 item 7); measure.log is the run's
    output, one line per seed.

- name: twins_fj_gap04_calibration
  status: fresh_only
  outputs: [validation/calibration/twins/fj_gap04/calibration/calibration.json,
            validation/calibration/twins/fj_gap04/run.json]
  raw: [validation/calibration/twins/fj_gap04/dataset.yaml]
  fresh:
    full:
      command: "python -m validation.calibration.twins.twins calibrate fj_gap04 --workers 2 --model auto"
      cost: "25-40 min on 2 workers: 610 lab tests, 0.8-1.3 CPU-hours (calibrate.log, run.json)"
  notes: >-
    The unattended calibration of the flat-jointed twin (issue 28 item 7): search at tiny
    fidelity, four verifications at fast fidelity on packing seeds 1-8.

- name: twins_fj_gap04_run_material
  status: fresh_only
  outputs: [validation/calibration/twins/fj_gap04/run_material/summary.json]
  raw: [validation/calibration/twins/fj_gap04/calibration/material.yaml]
  fresh:
    full:
      command: "rocklab run validation/calibration/twins/fj_gap04/calibration/material.yaml --out {out} --workers 2"
      cost: "about 2 min on 2 workers: the calibrated flat-jointed twin's programme at fast fidelity on packing seeds 1-3"
  notes: >-
    The written material.yaml run as a user runs it: its three seeds' means repeat the
    calibration's answer verification on those seeds digit for digit (tests/validation/test_twins.py).

- name: twins_fj_gap04_notes
  status: no_raw
  outputs: [validation/calibration/twins/fj_gap04/NOTES.md]
  reason: "a run notebook: its figures are read from calibrate.log beside it and calibration.json; the verdict is twins.md, rendered"
  notes: >-
    What the twin's calibration showed, and how it was run.

- name: twins_report
  status: rendered
  outputs: [validation/calibration/twins/twins.md]
  raw: [validation/calibration/twins/pb_gap03/calibration/calibration.json,
        validation/calibration/twins/pb_gap03/run.json,
        validation/calibration/twins/pb_gap03/measured.json,
        validation/calibration/twins/fj_gap04/calibration/calibration.json,
        validation/calibration/twins/fj_gap04/run.json,
        validation/calibration/twins/fj_gap04/measured.json,
        validation/calibration/twins/twins.py]
  render: python -m validation.calibration.twins.twins report
  notes: >-
    Issue 28 item 7: each twin's calibrated means at the verification against max(5 %, 2.5
    standard errors of the difference).

- name: twins_pb_gap03_run_material
  status: fresh_only
  outputs: [validation/calibration/twins/pb_gap03/run_material/summary.json]
  raw: [validation/calibration/twins/pb_gap03/calibration/material.yaml]
  fresh:
    full:
      command: "rocklab run validation/calibration/twins/pb_gap03/calibration/material.yaml --out {out} --workers 1"
      cost: "about 8 min on one core: the calibrated twin's programme at fast fidelity on packing seeds 1-3"
  notes: >-
    The written material.yaml run as a user runs it: its three seeds' means repeat the
    calibration's last verification on those seeds digit for digit (tests/validation/test_twins.py).

- name: twins_pb_gap03_rerun_trust_region
  status: fresh_only
  outputs: [validation/calibration/twins/pb_gap03/rerun_trust_region/calibration.json]
  raw: [validation/calibration/twins/pb_gap03/dataset.yaml]
  fresh:
    full:
      command: "rocklab calibrate validation/calibration/twins/pb_gap03 --model parallel_bond --fidelity tiny --verify fast --seeds 2 --verify-iterations 3 --workers 2 --out {out} --force"
      cost: "about 20 min on 2 workers: 450 lab tests, 0.67 CPU-hours (calibrate.log beside it)"
  notes: >-
    The parallel-bond twin calibrated again with the trust-region corrections (issue 28 item
    7); NOTES.md compares it with the first run.

- name: twins_pb_gap03_notes
  status: no_raw
  outputs: [validation/calibration/twins/pb_gap03/NOTES.md]
  reason: "a run notebook: its figures are read from calibrate.log and calibrate_interrupted.log beside it, invocation by invocation; the verdict is twins.md, rendered"
  notes: >-
    What each invocation of the twin's calibration showed, and how to re-run it.

- name: grainlearning_baseline
  status: rendered
  outputs: [validation/calibration/grainlearning/baseline.md]
  raw: [validation/calibration/grainlearning/twin.json,
        validation/calibration/grainlearning/rocklab.json,
        validation/calibration/grainlearning/gl_raw.json,
        validation/calibration/grainlearning/gl_scaled.json,
        validation/calibration/grainlearning/verify_raw.json,
        validation/calibration/grainlearning/verify_scaled.json,
        validation/calibration/grainlearning/truth.json,
        validation/calibration/grainlearning/baseline.py]
  render: python -m validation.calibration.grainlearning.baseline report
  notes: >-
    Issue 28 item 1: GrainLearning's iterative Bayesian filter and rocklab's calibrator on one
    tiny twin, one programme, one seed per evaluation; lab tests to 5 % on every property. The
    raw files are re-made by `python -m validation.calibration.grainlearning.baseline twin`,
    `... rocklab` and `... gl raw` (GrainLearning in its own environment, requirements-gl.txt);
    on a loaded 2-core host a tiny programme took 30-90 s of wall (about 7-20 s of CPU).

- name: calibration_readme
  status: prose
  outputs: [validation/calibration/README.md]
  allow: ["5 % on all six"]   # the goal of issue 11, not a measurement
  notes: >-
    A guide to the folder's runs and to the rendered reports that hold their figures (steps.md,
    reach_map.md).

# ---------------------------------------------------------------------------- diagnosis
- name: diagnosis_barun
  status: rendered
  outputs: [validation/diagnosis/barun.md]
  raw: [validation/diagnosis/barun_pb_fast/findings.json, validation/diagnosis/barun_pb_fast/run.json,
        rocklab/data/reach, validation/calibration/reach_map.md]
  render: python -m validation.diagnosis.barun

- name: diagnosis_barun_run
  status: fresh_only
  outputs: [validation/diagnosis/barun_pb_fast/report.md, validation/diagnosis/barun_pb_fast/findings.json,
            validation/diagnosis/barun_pb_fast/run.json]
  raw: [rocklab/data/datasets/barun_dolomite, specs/barun_dolomite_parallel_bond_2026-12-13.yaml]
  fresh:
    full:
      command: python -m validation.diagnosis.barun --run
      cost: "fast fidelity, 3 seeds, flat-joint extension: 15-30 min on one core; rewrites barun_pb_fast/ in place"

- name: real_rocks
  status: fresh_only
  outputs: [validation/diagnosis/carrara_marble.md, validation/diagnosis/carrara_marble_tiny/report.md,
            validation/diagnosis/carrara_marble_tiny/findings.json,
            validation/diagnosis/dunnville_sandstone.md, validation/diagnosis/dunnville_sandstone_tiny/report.md,
            validation/diagnosis/dunnville_sandstone_tiny/findings.json]
  raw: [rocklab/data/datasets/carrara_marble, rocklab/data/datasets/dunnville_sandstone]
  fresh:
    ci:
      command: python -m validation.diagnosis.real_rocks --fidelity tiny --seeds 4
      cost: "42 lab tests per rock at tiny fidelity, about 4 min wall per rock on the shared machine; rewrites the files in place"
  notes: >-
    The .md is written from the live diagnosis (simulated peaks per seed), which findings.json
    does not keep, so it cannot be re-rendered from the committed files.

- name: curvature_fast
  status: rendered
  outputs: [validation/diagnosis/curvature_fast.md]
  raw: [validation/diagnosis/curvature_fast.jsonl]
  render: python -m validation.diagnosis.curvature_fast --fidelity fast --report
  fresh:
    full:
      command: python -m validation.diagnosis.curvature_fast --fidelity fast
      cost: "nine calibrated diagnoses at fast fidelity, about 3 CPU min each (hb20_10seeds 6); appends the data sets not yet in curvature_fast.jsonl"

- name: lr_calibration
  status: rendered
  outputs: [validation/diagnosis/lr_calibration.md]
  raw: [validation/diagnosis/lr_calibration.json]
  render: python -m validation.diagnosis.lr_calibration report
  fresh:
    full:
      command: python -m validation.diagnosis.lr_calibration run
      cost: "closed form, 9 cases x 4000 Gaussian nulls, about 2 CPU min; rewrites lr_calibration.json"

- name: curvature_bound
  status: rendered
  outputs: [validation/diagnosis/curvature_bound.md]
  raw: [validation/diagnosis/curvature_bound.json]
  render: python -m validation.diagnosis.curvature_bound report
  fresh:
    full:
      command: python -m validation.diagnosis.curvature_bound run
      cost: "closed form, 48 designs x 500 Gaussian realisations plus the engine case hb20 of curvature_fast.jsonl, about 1 CPU min; rewrites curvature_bound.json"

- name: power
  status: rendered
  outputs: [validation/diagnosis/power.md]
  raw: [validation/diagnosis/power.json, validation/diagnosis/power_counts.csv]
  render: python -m validation.diagnosis.power --render
  fresh:
    full:
      command: python -m validation.diagnosis.power --reps 20 --null-reps 1000
      cost: "closed-form surrogate, about 16 min on one core (4,300 diagnosed data sets); rewrites the raw files in place"

- name: power_engine_tiny
  status: rendered
  outputs: [validation/diagnosis/power_engine_tiny.md]
  raw: [validation/diagnosis/power_engine_tiny.json, validation/diagnosis/power_engine_tiny_counts.csv,
        validation/diagnosis/power_baseline_tiny.json, validation/diagnosis/power_engine_tiny_notes.md,
        validation/diagnosis/power_engine_tiny_run1.log]
  render: python -m validation.diagnosis.power --baseline engine --fidelity tiny --render
  fresh:
    full:
      command: python -m validation.diagnosis.power --baseline engine --fidelity tiny --effects strength_scatter
      cost: "6 engine baseline seeds at tiny fidelity (cached in power_baseline_tiny.json) plus the sweeps; about an hour"
  notes: >-
    The generated part only; the hand-written section from power_engine_tiny_run1.log is
    appended verbatim from power_engine_tiny_notes.md (entry power_engine_tiny_notes).

- name: power_engine_fast
  status: rendered
  outputs: [validation/diagnosis/power_engine_fast.md]
  raw: [validation/diagnosis/power_engine_fast.json, validation/diagnosis/power_engine_fast_counts.csv,
        validation/diagnosis/power_baseline_fast.json]
  render: python -m validation.diagnosis.power --baseline engine --fidelity fast --render
  fresh:
    full:
      command: python -m validation.diagnosis.power --baseline engine --fidelity fast --reps 20 --null-reps 200
      cost: "6 engine baseline seeds at the cheap fidelity (about 8 CPU min, cached in power_baseline_fast.json) plus the sweeps and 6 null programmes against it, about 10 CPU min"

- name: interlock_flat_joint
  status: rendered
  outputs: [validation/diagnosis/interlock_flat_joint.md]
  raw: [validation/diagnosis/interlock_flat_joint.jsonl, validation/diagnosis/interlock_flat_joint,
        validation/diagnosis/interlock_fast.jsonl]
  render: python -m validation.diagnosis.interlock_flat_joint report
  fresh:
    full:
      command: python -m validation.diagnosis.interlock_flat_joint run
      cost: "the flat-jointed data set (5 packing seeds, UCS, Brazilian, triaxial at 4 levels, cheap fidelity) and its diagnosis against the parallel bond (6 seeds), 21 CPU min; appends a line and rewrites interlock_flat_joint/"

- name: interlock_fast
  status: rendered
  outputs: [validation/diagnosis/interlock_fast.md]
  raw: [validation/diagnosis/interlock_fast.jsonl, validation/diagnosis/interlock_fast,
        validation/diagnosis/interlock_fast_extend.jsonl]
  render: python -m validation.diagnosis.interlock_fast report
  fresh:
    full:
      command: python -m validation.diagnosis.interlock_fast run
      cost: "three engine data sets (hidden rolling friction 0, 0.8, 1.5; 5 packing seeds) diagnosed at the cheap fidelity, about 12 CPU min each; appends to interlock_fast.jsonl and rewrites interlock_fast/mu_*/ (the engine data each diagnosis saw, which tests/analysis/test_diagnosis_interlock.py replays)"

- name: power_engine_tiny_notes
  status: rendered
  outputs: [validation/diagnosis/power_engine_tiny_notes.md]
  raw: [validation/diagnosis/power_engine_tiny_run1.log]
  render: python -m validation.diagnosis.power_engine_tiny_notes
  notes: >-
    The counts of a stopped first engine-baseline run, parsed from its log (that run wrote no
    other raw file).

- name: sensitivity
  status: rendered
  outputs: [validation/diagnosis/sensitivity.md]
  raw: [validation/diagnosis/sensitivity.json, validation/diagnosis/interlock_tiny.json]
  render: python -m validation.diagnosis.sensitivity report
  fresh:
    full:
      command: python -m validation.diagnosis.sensitivity run --reps 40
      cost: "closed-form, about 2 CPU min; python -m validation.diagnosis.interlock_tiny (engine, tiny fidelity, about 3 CPU min) rewrites interlock_tiny.json; both overwrite their raw file"

- name: timing
  status: rendered
  outputs: [validation/diagnosis/timing.md]
  raw: [validation/diagnosis/timing/runs.jsonl]
  render: python -m validation.diagnosis.timing report
  fresh:
    full:
      command: python -m validation.diagnosis.timing run
      cost: "four diagnoses at fast fidelity on one pinned core, about 8 CPU min; appends to timing/runs.jsonl"

# ---------------------------------------------------------------------------- L32 studies
- name: flat_joint_anova
  status: rendered
  outputs: [validation/flat_joint/anova_regression.md, validation/flat_joint/anova.json,
            validation/flat_joint/regression.json, rocklab/data/reach/flat_joint.csv]
  raw: [validation/flat_joint/study/results.csv, validation/flat_joint/study/plan.json,
        validation/flat_joint/study/runs, validation/flat_joint/study/attempts,
        validation/flat_joint/study/study.yaml]
  render: python -m validation.flat_joint.analyse
  also_writes: [validation/flat_joint/fstats.png, validation/flat_joint/fstats.svg]
  volatile: ['\(commit [0-9a-f]{7,40}\)']
  json_rtol: 1.0e-9
  fresh:
    full:
      command: rocklab study run validation/flat_joint/study.yaml --out {out}
      cost: "32 runs x 5 lab tests at tiny fidelity, about 0.5 worker-hours"

- name: l32_comparison
  status: rendered
  outputs: [validation/l32/comparison.md, validation/l32/comparison.json]
  raw: [validation/l32/study/results.csv, validation/l32/study/plan.json, validation/l32/study/runs,
        validation/l32/study/attempts, validation/l32/study/study.yaml, validation/l32/servo,
        validation/l32/pfc5]
  render: python -m validation.l32.compare
  json_rtol: 1.0e-9
  fresh:
    full:
      command: rocklab study run specs/study_l32_paper.yaml --out {out} --workers 2
      cost: "32 runs x 5 lab tests at the paper's geometry, about 10 worker-hours"

- name: l32_brazilian_revision2
  status: rendered
  outputs: [validation/l32/brazilian_revision2.md]
  raw: [validation/l32/brazilian_revision2.json, validation/l32/servo, validation/l32/pfc5]
  render: python -m validation.l32.brazilian_revision2 report --md validation/l32/brazilian_revision2.md
  fresh:
    full:
      command: python -m validation.l32.brazilian_revision2 run --json {out}/brazilian_revision2.json
      cost: "64 Brazilians at the paper's geometry, about 20 CPU-minutes"
  notes: >-
    The L32 studies' Brazilians alone, on the build the rows name, by revision 2 of the test
    (TS at the split) beside their records' revision-1 TS (the maximum).

- name: l32_readme
  status: prose
  outputs: [validation/l32/README.md]
  allow: ["20 MPa"]   # the design's confinements (5, 10 and 20 MPa)
  notes: >-
    How the studies are run and resumed; their figures are in comparison.md.

# ---------------------------------------------------------------------------- the paper
- name: paper_anova
  status: rendered
  outputs: [validation/paper/anova_regression.md, validation/paper/anova_table5.json,
            validation/paper/regression_table5.json]
  raw: [rocklab/data/paper/dang2021_table5_orthogonal_L32.csv]
  render: python -m validation.paper.make_anova_report
  also_writes: [validation/paper/fstats_table5.png, validation/paper/fstats_table5.svg]
  json_rtol: 1.0e-9

- name: reference_set
  status: rendered
  outputs: [validation/paper/reference_set/report.md, validation/paper/reference_set/report.json]
  raw: [validation/paper/reference_set]
  render: python -m validation.paper.reference_set report
  json_rtol: 1.0e-9
  notes: >-
    A genesis option is recomputed by `python -m validation.paper.reference_set run --label LABEL
    --fidelity fast --genesis KEY=VALUE ...` (the 38 published PFC2D runs, about 12 CPU minutes
    at fast fidelity); runs.jsonl is appended run by run and resumes.

- name: genesis_search
  status: rendered
  outputs: [validation/paper/genesis_search/report.md, validation/paper/genesis_search/report.json]
  raw: [validation/paper/genesis_search/servo, validation/paper/genesis_search/distribute,
        validation/paper/genesis_search/distribute_servo]
  render: python -m validation.paper.genesis_search analyse
  json_rtol: 1.0e-9
  notes: >-
    The three studies are recomputed by `rocklab study run validation/paper/genesis_search/PROC/study.yaml
    --out validation/paper/genesis_search/PROC/study` (112 + 56 + 28 programmes at fast fidelity,
    about 80 CPU minutes); `python -m validation.paper.genesis_search plan` rewrites their design and spec files.

- name: paper_step6_runs
  status: fresh_only
  outputs: [validation/paper/step6_pfc5/summary.json, validation/paper/step6_gap01/summary.json,
            validation/paper/step6_gap03/summary.json]
  raw: [specs/barun_dolomite_paper_step6.yaml, validation/paper/step6_gap03/spec.yaml,
        validation/paper/step6_pfc5/printed.txt, validation/paper/step6_gap01/printed.txt]
  fresh:
    full:
      command: "rocklab run specs/barun_dolomite_paper_step6.yaml --out {out}"
      cost: "about 8-20 min wall on 2 cores (the paper's geometry, parallel bond); step6_gap03 likewise with its spec.yaml"
  notes: >-
    The paper's step-6 material at the paper's geometry: under the pfc5 preset (step6_pfc5),
    under the preset's earlier value g_i 0.1 (step6_gap01, the same spec run before the preset
    changed) and with g_i 0.3 written out (step6_gap03); quoted in
    validation/paper/engine_vs_pfc.md and the README.

- name: engine_vs_pfc
  status: rendered
  outputs: [validation/paper/engine_vs_pfc.md]
  raw: [validation/paper/installation_gap/runs.jsonl, validation/paper/step6_pfc5/summary.json,
        validation/paper/step6_gap01/summary.json,
        validation/paper/step6_gap03/summary.json, validation/l32/comparison.json,
        validation/paper/reference_set/report.json, validation/paper/genesis_search/report.json,
        validation/paper/genesis_search/servo, rocklab/data/paper/dang2021_table6_calibration_steps.csv]
  render: python -m validation.paper.engine_vs_pfc
  fresh:
    full:
      command: python -m validation.paper.installation_gap run
      cost: "seven gaps x (UCS + Brazilian) at the paper's geometry, about 1.5 CPU min per gap; appends to installation_gap/runs.jsonl (gaps already there are skipped: delete the file to recompute)"
  notes: >-
    The other raw files are made by their own entries (paper_step6_runs, l32_comparison,
    reference_set, genesis_search).

# ---------------------------------------------------------------------------- loading
- name: stop_rule
  status: rendered
  outputs: [validation/quasistatic/stop_rule.md]
  raw: [validation/quasistatic/stop_rule.jsonl]
  render: python -m validation.quasistatic.stop_rule report
  fresh:
    full:
      command: python -m validation.quasistatic.stop_rule run --gaps 0.001
      cost: "38 triaxial tests (3 confinements each) at the cheap fidelity, about 20 CPU min; `extract validation/l32/servo` adds the L32 study's paper-geometry curves from its .h5 files (not committed); both append to stop_rule.jsonl"

- name: ucs_post_peak
  status: rendered
  mode: embedded
  outputs: [validation/quasistatic/ucs_post_peak.md]
  raw: [validation/calibration/barun_main_job/steps, validation/quasistatic/adaptive_loading/curves]
  render: python -m validation.quasistatic.ucs_post_peak

- name: rate_halving
  status: rendered
  outputs: [validation/quasistatic/rate_halving.md, validation/quasistatic/rate_halving_adaptive.md,
            validation/quasistatic/rate_halving_constant.md]
  raw: [validation/quasistatic/rate_halving.json, validation/quasistatic/rate_halving_adaptive.json,
        validation/quasistatic/rate_halving_constant.json]
  render: python -m validation.quasistatic.rate_halving --render validation/quasistatic/rate_halving.json validation/quasistatic/rate_halving_adaptive.json validation/quasistatic/rate_halving_constant.json
  fresh:
    full:
      command: python -m validation.quasistatic.rate_halving --loading adaptive
      cost: "UCS + Brazilian at the paper's geometry at two speeds, about 20 min on one core; rewrites the files in place"

- name: rate_ensemble
  status: rendered
  mode: embedded
  outputs: [validation/quasistatic/rate_ensemble.md]
  raw: [validation/quasistatic/rate_ensemble.jsonl]
  render: python -m validation.quasistatic.rate_ensemble --render
  fresh:
    full:
      command: python -m validation.quasistatic.rate_ensemble --seeds 1 12
      cost: "UCS + Brazilian at the paper's geometry at 0.1, 0.05 and 0.025 m/s on 12 packings, about 45 CPU min; appends to rate_ensemble.jsonl (rows already there are skipped: delete the file to recompute); the committed file also holds the runs of the commands in rate_ensemble.md"
  notes: >-
    The tables are rendered; the findings around them are prose.

- name: rate_ensemble_barun
  status: rendered
  mode: embedded
  outputs: [validation/quasistatic/rate_ensemble_barun.md]
  raw: [validation/quasistatic/rate_ensemble_barun.jsonl]
  render: python -m validation.quasistatic.rate_ensemble --render --material barun
  fresh:
    full:
      command: python -m validation.quasistatic.rate_ensemble --material barun --seeds 1 8 --velocities 0.1 0.05 --tests triaxial_5 triaxial_10 triaxial_20
      cost: "the main job's flat-jointed triaxial at 5, 10 and 20 MPa, at 0.1 and 0.05 m/s, on the paper's geometry: about 2.8 million steps a packing seed, 45-70 CPU min each; appends to rate_ensemble_barun.jsonl (rows already there are skipped); the committed file also holds the rows of the main job's three-seed run (--from-run) and of the commands in rate_ensemble_barun.md"
  notes: >-
    Issue 32 item 1. The tables are rendered; the findings around them are prose.

- name: adaptive_loading
  status: rendered
  mode: embedded
  outputs: [validation/quasistatic/adaptive_loading.md]
  raw: [validation/quasistatic/adaptive_loading/runs.jsonl]
  render: python -m validation.quasistatic.adaptive_loading.summarize
  notes: >-
    The tables (runs, ensembles, adaptive vs constant) are rendered; the findings around them
    are prose. The curves (adaptive_loading/curves/*.npz) are kept for the figures of the text.

# ---------------------------------------------------------------------------- YADE
- name: yade_ci
  status: rendered
  outputs: [validation/yade/ci/results.md, validation/yade/ci/results.csv, validation/yade/results.md]
  raw: [validation/yade/ci/results.json]
  render: python -m rocklab.crosscheck.yade.report validation/yade
  fresh:
    ci:
      command: rocklab validate yade --size ci --check validation/yade/ci/results.json --out {out}
      cost: "19 CPU minutes, 10 min wall on a quiet 2-core host (2026-12-25; 15 of the YADE runs are the biaxial ensemble, about 1 CPU min each); needs YADE 2023.02a"
    full:
      command: rocklab validate yade --size full --out {out}
      cost: "12 packings, about 30 min on 2 free cores; no committed full-size raw file to check against"
  tolerance: "every row within its own tolerance_percent; at ci also every row of the committed validation/yade/ci/results.json reproduced within it (--check)"
  requires: ['$ROCKLAB_YADE:yade']
  timeout_s: 3600

- name: yade_examples
  status: rendered
  outputs: [validation/yade/examples/assembly_biaxial.json, validation/yade/examples/assembly_confined.json,
            validation/yade/examples/bonded_hex_bond_only.json, validation/yade/examples/bonded_random_bilinear.json,
            validation/yade/examples/bonded_random_bond_only.json, validation/yade/examples/two_particle_bending.json,
            validation/yade/examples/two_particle_shear.json, validation/yade/examples/two_particle_shear_compression.json,
            validation/yade/examples/two_particle_tension.json]
  raw: [validation/yade/make_examples.py]
  render: python -m validation.yade.make_examples

- name: yade_speed
  status: rendered
  outputs: [validation/yade/speed.md]
  raw: [benchmarks/results/yade_cohfrict_1thread.txt,
        benchmarks/results/throughput_pack10k_morton_next_to_yade.jsonl,
        benchmarks/results/throughput_pack10k_file_next_to_yade.jsonl]
  render: python -m validation.yade.speed
  fresh:
    full:
      command: "ONLY=yade bash benchmarks/run_all.sh"
      cost: "4 interleaved YADE / rocklab pairs on the shared 10,000-disk packing, about 5 min; rewrites the three raw files"
  requires: [$ROCKLAB_YADE:yade]

- name: yade_readme
  status: prose
  outputs: [validation/yade/README.md]
  notes: >-
    How the YADE side is run and why each modelling choice was made; every figure of the
    cross-check is in ci/results.md (rendered from ci/results.json).

# ---------------------------------------------------------------------------- benchmarks
- name: benchmarks_ucs_loading
  status: rendered
  mode: embedded
  outputs: [benchmarks/results.md]
  raw: [benchmarks/results/session4]
  render: python -m benchmarks.summarize_ucs_loading benchmarks/results/session4
  notes: The loading-schedule table of the 2026-12-17 08:40 update only.

- name: benchmarks_results
  status: rendered
  outputs: [benchmarks/results.md]
  raw: [benchmarks/results/session5/threads_100000_idle.json,
        benchmarks/results/session4/model_throughput.json,
        benchmarks/results/session3/throughput_pack10k_morton_1proc.json,
        benchmarks/results/session3/throughput_pack10k_file_1proc.json,
        benchmarks/results/session3/throughput_paper_1proc.json,
        benchmarks/results/yade_cohfrict_1thread.txt,
        benchmarks/results/throughput_pack10k_morton_next_to_yade.jsonl,
        benchmarks/results/throughput_pack10k_file_next_to_yade.jsonl,
        benchmarks/results/yade3d_cohfrict_1thread.txt,
        benchmarks/results/throughput3d_pack10k_morton_next_to_yade.jsonl, benchmarks/results/session4,
        benchmarks/results/session7, benchmarks/results/session9]
  render: python -m benchmarks.render_results
  fresh:
    full:
      command: sh benchmarks/run_all.sh
      cost: "about an hour of benchmarks on an idle 2-core machine (threads.py and model_throughput.py separately); the render then names the new raw files"

- name: benchmarks_history
  status: no_raw
  outputs: [benchmarks/history.md]
  reason: "archive: the notebook of earlier benchmark rounds (older commits and hosts), each table naming its raw file under benchmarks/results/; the current figures are in results.md, rendered"

# ---------------------------------------------------------------------------- the README
- name: readme
  status: rendered
  mode: embedded
  outputs: [README.md]
  raw: [validation/calibration/barun_main_job/steps, validation/calibration/barun_main_job/summary.json,
        validation/paper/step6_pfc5/summary.json, validation/paper/reference_set/report.json,
        validation/l32/comparison.json, rocklab/data/paper/dang2021_table7_actual_vs_simulated.csv,
        rocklab/data/paper/dang2021_table6_calibration_steps.csv,
        benchmarks/results/session20/main_job_3seeds.json]
  render: python -m validation.readme_figures
  notes: >-
    The README's measured figures are the tables of "Results at a glance", printed by the
    render; the rest of the README is prose without measured figures (parameters, designs).
