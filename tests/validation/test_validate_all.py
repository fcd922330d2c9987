"""``rocklab validate all`` and ``validation/manifest.yaml`` (issue 15: no validation figure can go
stale).

* the manifest lists every committed report (a new .md under ``validation/``, or a .json that
  is neither an entry's output nor under its raw files, fails here until it has an entry);
* every ``rendered`` entry re-renders byte for byte from its committed raw files (the CI check,
  one test per entry) and the committed files are unchanged afterwards; the renders run in a
  copy of the checkout's tracked files (as they are in the work tree), because a render
  rewrites its reports in place until the runner puts the committed bytes back, and under
  pytest-xdist another worker may read one of them meanwhile (``README.md``, the reach table
  ``rocklab/data/reach/flat_joint.csv``) or re-render another entry with the same output
  (``benchmarks/results.md``);
* on a small repository tree in a temporary folder: an altered committed report is STALE with
  exit 1 and its committed bytes are put back; a failing or interrupted render restores them
  too; volatile masks and the JSON tolerance accept only what they claim to; bad input exits 2
  naming the field and the value.
"""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from rocklab.cli import app
from validation import manifest as M

REPO = Path(__file__).resolve().parents[2]
MANIFEST = REPO / "validation" / "manifest.yaml"


def _tracked(*paths: str) -> list[str]:
    proc = subprocess.run(["git", "-C", str(REPO), "ls-files", "-z", *paths], capture_output=True)
    if proc.returncode != 0:  # not a git checkout (an sdist): walk the tree instead
        files = [p.relative_to(REPO).as_posix() for d in paths for p in (REPO / d).rglob("*")
                 if p.is_file() and (REPO / d).exists()]
        return sorted(set(files) | {d for d in paths if (REPO / d).is_file()})
    return [p for p in proc.stdout.decode().split("\0") if p]


def _committed_manifest() -> M.Manifest:
    return M.load(MANIFEST)


# ------------------------------------------------------------------ the committed manifest

def test_manifest_lists_every_committed_report():
    man = _committed_manifest()
    outputs = {o for e in man.entries for o in e.outputs}
    reports = [p for p in _tracked("validation") if p.endswith(".md")] + ["benchmarks/results.md"]
    missing = [p for p in reports if p not in outputs]
    assert not missing, f"committed reports without a manifest entry: {missing}"


def test_every_committed_json_is_an_output_or_a_raw_file():
    man = _committed_manifest()
    covered = {o for e in man.entries for o in e.outputs + e.raw + e.also_writes}

    def is_covered(p: str) -> bool:
        return any(p == c or p.startswith(c.rstrip("/") + "/") for c in covered)

    loose = [p for p in _tracked("validation") if p.endswith(".json") and not is_covered(p)]
    assert not loose, f"committed JSON under validation/ that no manifest entry accounts for: {loose}"


def test_manifest_entries_are_well_formed():
    man = _committed_manifest()
    assert man.root.resolve() == REPO.resolve()
    by_status = {s: [e for e in man.entries if e.status == s] for s in M.STATUSES}
    assert by_status["rendered"] and by_status["no_raw"]
    for e in by_status["no_raw"]:
        assert e.reason and "\n" not in e.reason.strip(), e.name
    # the reports issue 15 named as having no raw file are now rendered from one
    rendered = {o for e in by_status["rendered"] for o in e.outputs}
    for p in ("validation/paper/engine_vs_pfc.md", "validation/diagnosis/sensitivity.md",
              "validation/diagnosis/timing.md", "README.md"):
        assert p in rendered, p
    for e in by_status["rendered"]:
        argv = M._command(e.render)
        if argv[1:2] != ["-m"]:  # a script of the repository: it must be committed
            assert (REPO / argv[1]).is_file(), (e.name, argv)
    text = MANIFEST.read_text()
    # no folder of this machine: the checkout, the folder above it, a temporary folder
    for here in (REPO.resolve(), REPO.resolve().parent):
        assert str(here) + "/" not in text
    assert "/tmp/" not in text


RENDERED = [e.name for e in M.load(MANIFEST).entries if e.status == "rendered"]


def _git_path(*args: str) -> str | None:
    proc = subprocess.run(["git", "-C", str(REPO), "rev-parse", *args], capture_output=True,
                          text=True)
    return proc.stdout.strip() if proc.returncode == 0 and proc.stdout.strip() else None


@pytest.fixture(scope="module")
def checkout_copy(tmp_path_factory) -> tuple[Path, dict]:
    """The checkout's tracked files, copied as they are in the work tree (about 14 MB), and
    the git environment that makes the copy the checkout's work tree for the renders' ``git``
    calls (the commit a report names, ``--dirty``) on a copy of the index, so git never writes
    the checkout's own: the renders below run there, and no other test ever reads a report
    while it is rewritten."""
    dst = tmp_path_factory.mktemp("checkout")
    for rel in _tracked("."):
        src = REPO / rel
        if src.is_file():  # a tracked file deleted in the work tree stays deleted
            (dst / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst / rel)
    env: dict[str, str] = {}
    git_dir, index = _git_path("--absolute-git-dir"), _git_path("--git-path", "index")
    if git_dir and index:  # not an sdist
        index_path = Path(index) if Path(index).is_absolute() else REPO / index
        own_index = dst.parent / f"{dst.name}.git-index"
        shutil.copy2(index_path, own_index)
        env = {"GIT_DIR": git_dir, "GIT_WORK_TREE": str(dst), "GIT_INDEX_FILE": str(own_index)}
    return dst, env


@pytest.mark.slow
@pytest.mark.parametrize("name", RENDERED)
def test_committed_report_re_renders_identically(name, checkout_copy, monkeypatch):
    """The CI check: re-render from the committed raw files; nothing may differ, and the
    committed outputs (and figures) are byte for byte what they were before."""
    checkout_copy, git_env = checkout_copy
    for k, v in git_env.items():
        monkeypatch.setenv(k, v)
    man = M.load(checkout_copy / "validation" / "manifest.yaml")
    root = man.root
    assert root.resolve() == checkout_copy.resolve()
    (entry,) = M.select(man, [name])
    for p in entry.outputs + entry.also_writes + entry.raw:  # the copy is the checkout
        assert (root / p).is_file() == (REPO / p).is_file(), p
        if (REPO / p).is_file():
            assert (root / p).read_bytes() == (REPO / p).read_bytes(), p
    before = {p: (root / p).read_bytes() for p in entry.outputs + entry.also_writes
              if (root / p).is_file()}
    (outcome,) = M.run(man, [entry], render_only=True)
    after = {p: (root / p).read_bytes() for p in entry.outputs + entry.also_writes
             if (root / p).is_file()}
    assert after == before, "validate all changed a committed file"
    assert outcome.state == "ok", f"{name}: {outcome.state}\n{outcome.detail}"


# ------------------------------------------------------------------ a small repository tree

MAKE = """\
import json, sys
from pathlib import Path
raw = json.loads(Path("raw.json").read_text())
Path("report.md").write_text(f"# report (commit {raw['commit']})\\n\\nUCS {raw['ucs']:.2f} MPa\\n")
Path("fig.svg").write_text("<svg>" + raw['commit'] + "</svg>")
if len(sys.argv) > 1:
    print("boom: the render failed", file=sys.stderr)
    raise SystemExit(3)
"""


def _tree(tmp_path: Path, report: str, *, more: str = "") -> Path:
    (tmp_path / "validation").mkdir()
    (tmp_path / "raw.json").write_text(json.dumps({"commit": "abc1234", "ucs": 126.84}))
    (tmp_path / "make.py").write_text(MAKE)
    (tmp_path / "report.md").write_text(report)
    (tmp_path / "fig.svg").write_text("<svg>committed</svg>")
    (tmp_path / "validation" / "manifest.yaml").write_text(textwrap.dedent(f"""\
        entries:
        - name: report
          status: rendered
          outputs: [report.md]
          raw: [raw.json]
          render: python make.py
          also_writes: [fig.svg]
        - name: prose
          status: no_raw
          outputs: [report.md]
          reason: written by hand
        """) + more)
    return tmp_path / "validation" / "manifest.yaml"


GOOD = "# report (commit abc1234)\n\nUCS 126.84 MPa\n"


def _all(cli, manifest: Path, *args: str):
    return cli.invoke(app, ["validate", "all", "--manifest", str(manifest), *args])


def test_reproduced_report_is_ok_and_no_raw_is_listed(tmp_path, cli):
    man = _tree(tmp_path, GOOD)
    res = _all(cli, man, "--render-only", "--json", str(tmp_path / "s.json"))
    assert res.exit_code == 0, res.output
    assert "ok     report" in res.output
    assert "NO RAW prose" in res.output and "have NO RAW file" in res.output
    assert (tmp_path / "fig.svg").read_text() == "<svg>committed</svg>"  # figure put back
    doc = json.loads((tmp_path / "s.json").read_text())
    assert doc["passed"] and doc["counts"] == {"ok": 1, "NO RAW": 1}


def test_a_prose_report_may_state_no_measured_figure(tmp_path, cli):
    """status prose: ok while the guide holds no number with a measurement's unit or a
    percentage outside code and the allowed design values; a figure typed in fails, exit 1,
    naming the file and the figure."""
    from validation.manifest import prose_figures

    text = ("Confinements 5, 10 and 20 MPa (the design). Run `rocklab run x --timeout 30 s`:\n"
            "```\nUCS 126.8 MPa\n```\nSee comparison.md for the offsets.\n")
    assert prose_figures(text, ["20 MPa"]) == []
    assert prose_figures(text) == ["20 MPa"]
    assert prose_figures("UCS is −40.6 % off, 1.5x faster, 33 min, 12.3° high") == [
        "−40.6 %", "1.5x", "33 min", "12.3°"]
    guide = "# guide\n\nThe figures are in report.md; confinements 5, 10 and 20 MPa.\n"
    more = textwrap.dedent("""\
        - name: guide
          status: prose
          outputs: [guide.md]
          allow: ["20 MPa"]
        """)
    (tmp_path / "guide.md").write_text(guide)
    man = _tree(tmp_path, GOOD, more=more)
    res = _all(cli, man, "--render-only", "--only", "guide")
    assert res.exit_code == 0 and "PROSE guide" in res.output, res.output
    (tmp_path / "guide.md").write_text(guide + "UCS came out 12 % low.\n")
    res = _all(cli, man, "--render-only", "--only", "guide")
    assert res.exit_code == 1 and "guide.md: 12 %" in res.output, res.output


def test_altered_committed_report_is_stale_exit_1_and_restored(tmp_path, cli):
    altered = GOOD.replace("126.84", "130.00")
    man = _tree(tmp_path, altered)
    res = _all(cli, man, "--render-only")
    assert res.exit_code == 1, res.output
    assert "STALE  report" in res.output
    assert "-UCS 130.00 MPa" in res.output and "+UCS 126.84 MPa" in res.output
    assert (tmp_path / "report.md").read_text() == altered  # the committed bytes, not the render
    assert (tmp_path / "fig.svg").read_text() == "<svg>committed</svg>"


def test_volatile_masks_the_commit_only(tmp_path, cli):
    other_commit = GOOD.replace("abc1234", "fff0000")
    vol = "volatile: ['\\(commit [0-9a-f]{7}\\)']\n"
    man = _tree(tmp_path, other_commit)
    assert _all(cli, man, "--render-only", "--only", "report").exit_code == 1  # no mask: stale
    man.write_text(man.read_text().replace("  also_writes: [fig.svg]\n",
                                            "  also_writes: [fig.svg]\n  " + vol))
    assert _all(cli, man, "--render-only", "--only", "report").exit_code == 0
    (tmp_path / "report.md").write_text(other_commit.replace("UCS 126.84", "UCS 126.85"))
    res = _all(cli, man, "--render-only", "--only", "report")
    assert res.exit_code == 1 and "UCS 126.85" in res.output


def test_json_tolerance_accepts_last_digit_noise_only(tmp_path, cli):
    (tmp_path / "validation").mkdir()
    (tmp_path / "mk.py").write_text("import json, pathlib\npathlib.Path('out.json').write_text("
                                    "json.dumps({'r2': 0.8151105875929745, 'n': 32}))\n")
    (tmp_path / "validation" / "manifest.yaml").write_text(
        "entries:\n- {name: j, status: rendered, outputs: [out.json], raw: [mk.py], "
        "render: python mk.py, json_rtol: 1.0e-9}\n")
    man = tmp_path / "validation" / "manifest.yaml"
    (tmp_path / "out.json").write_text(json.dumps({"r2": 0.8151105875929724, "n": 32}))
    assert _all(cli, man, "--render-only").exit_code == 0
    (tmp_path / "out.json").write_text(json.dumps({"r2": 0.8151106, "n": 32}))
    res = _all(cli, man, "--render-only")
    assert res.exit_code == 1 and "STALE" in res.output
    assert json.loads((tmp_path / "out.json").read_text())["r2"] == 0.8151106


def test_embedded_tables_must_appear_verbatim(tmp_path, cli):
    (tmp_path / "validation").mkdir()
    (tmp_path / "t.py").write_text("print('| a | b |\\n|---|---|\\n| 1 | 2 |')\n")
    (tmp_path / "r.md").write_text("# prose\n\nwords\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\nmore\n")
    (tmp_path / "validation" / "manifest.yaml").write_text(
        "entries:\n- {name: e, status: rendered, mode: embedded, outputs: [r.md], raw: [t.py], "
        "render: python t.py}\n")
    man = tmp_path / "validation" / "manifest.yaml"
    assert _all(cli, man, "--render-only").exit_code == 0
    (tmp_path / "r.md").write_text("# prose\n\n| a | b |\n|---|---|\n| 1 | 3 |\n")
    res = _all(cli, man, "--render-only")
    assert res.exit_code == 1 and "not found verbatim" in res.output


def test_failed_render_is_an_error_and_restores(tmp_path, cli):
    man = _tree(tmp_path, GOOD.replace("126.84", "1.00"))
    man.write_text(man.read_text().replace("render: python make.py", "render: python make.py fail"))
    res = _all(cli, man, "--render-only", "--only", "report")
    assert res.exit_code == 1, res.output
    assert "ERROR  report" in res.output and "boom: the render failed" in res.output
    assert (tmp_path / "report.md").read_text() == GOOD.replace("126.84", "1.00")
    assert (tmp_path / "fig.svg").read_text() == "<svg>committed</svg>"


def test_interrupted_render_restores_the_committed_bytes(tmp_path, monkeypatch):
    man_path = _tree(tmp_path, GOOD)

    def interrupted(argv, root, timeout):
        (root / "report.md").write_text("half-written")
        (root / "new_file.md").write_text("left behind?")
        raise KeyboardInterrupt

    monkeypatch.setattr(M, "_run", interrupted)
    man = M.load(man_path)
    man.entries[0].also_writes.append("new_file.md")
    with pytest.raises(KeyboardInterrupt):
        M.run(man, man.entries[:1], render_only=True)
    assert (tmp_path / "report.md").read_text() == GOOD
    assert not (tmp_path / "new_file.md").exists()


def test_fresh_run_compares_within_its_tolerance(tmp_path, monkeypatch, cli):
    monkeypatch.delenv("CI", raising=False)
    more = textwrap.dedent("""\
        - name: fresh
          status: fresh_only
          outputs: [report.md]
          raw: [raw.json]
          fresh:
            ci: {command: "python check.py {out}", cost: seconds}
          tolerance: UCS within 1 %
        - name: needs
          status: fresh_only
          outputs: [report.md]
          raw: [raw.json]
          fresh:
            ci: {command: "python check.py {out}", cost: seconds}
          tolerance: anything
          requires: [no-such-program-rocklab]
        """)
    man = _tree(tmp_path, GOOD, more=more)
    (tmp_path / "check.py").write_text(
        "import sys, pathlib\nout = pathlib.Path(sys.argv[1]); out.mkdir(parents=True)\n"
        "(out / 'results.json').write_text('{}')\n"
        "raise SystemExit(0 if pathlib.Path('ok').exists() else 1)\n")
    res = _all(cli, man, "--only", "fresh,needs")
    assert res.exit_code == 1 and "FAIL   fresh" in res.output, res.output
    assert "SKIP   needs" in res.output
    (tmp_path / "ok").write_text("")
    res = _all(cli, man, "--only", "fresh", "--size", "ci")
    assert res.exit_code == 0 and "ok     fresh" in res.output, res.output
    assert _all(cli, man, "--only", "fresh", "--size", "full").exit_code == 0  # no full command
    monkeypatch.setenv("CI", "1")  # in CI a missing program fails instead of skipping
    res = _all(cli, man, "--only", "needs")
    assert res.exit_code == 1 and "ERROR  needs" in res.output, res.output


@pytest.mark.parametrize("args, where", [
    (["--only", "nosuch"], ["--only", "'nosuch'"]),
    (["--size", "huge"], ["--size", "'huge'"]),
])
def test_bad_options_exit_2(tmp_path, args, where, cli):
    res = _all(cli, _tree(tmp_path, GOOD), "--render-only", *args)
    assert res.exit_code == 2, res.output
    for w in where:
        assert w in res.stderr


@pytest.mark.parametrize("edit, field, value", [
    (("status: no_raw", "status: maybe"), "status", "'maybe'"),
    (("render: python make.py\n", "\n"), "render", "None"),
    (("outputs: [report.md]\n  raw", "outputs: [nothere.md]\n  raw"), "outputs", "'nothere.md'"),
    (("raw: [raw.json]", "raw: [/abs/raw.json]"), "raw", "'/abs/raw.json'"),
    (("reason: written by hand", "reasons: x"), "reasons", "'reasons'"),
])
def test_malformed_manifest_exits_2_naming_field_and_value(tmp_path, edit, field, value, cli):
    man = _tree(tmp_path, GOOD)
    text = man.read_text()
    assert edit[0] in text
    man.write_text(text.replace(edit[0], edit[1], 1))
    res = _all(cli, man, "--render-only")
    assert res.exit_code == 2, res.output
    assert str(man) in res.stderr and field in res.stderr and value in res.stderr, res.stderr
    assert (tmp_path / "report.md").read_text() == GOOD


def test_missing_manifest_exits_2(tmp_path, cli):
    res = _all(cli, tmp_path / "validation" / "manifest.yaml", "--render-only")
    assert res.exit_code == 2 and "manifest not found" in res.stderr
    assert str(tmp_path / "validation" / "manifest.yaml") in res.stderr


def test_outside_a_checkout_exits_2(tmp_path, monkeypatch, cli):
    """The runner is the checkout's (validation/manifest.py): elsewhere there is none to run."""
    monkeypatch.chdir(tmp_path)
    res = cli.invoke(app, ["validate", "all", "--render-only"])
    assert res.exit_code == 2
    assert "validate all needs a rocklab checkout" in res.stderr and str(tmp_path) in res.stderr


def test_help_stays_light():
    code = ("import sys\nfrom typer.testing import CliRunner\nfrom rocklab.cli import app\n"
            "r = CliRunner().invoke(app, ['validate', 'all', '--help'])\n"
            "assert r.exit_code == 0 and '--render-only' in r.output, r.output\n"
            "print(sorted(m for m in ('numpy', 'yaml', 'scipy', 'pandas') if m in sys.modules))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"
