"""Does the contributor's loop, ``pytest -m "not slow"``, reach every module of ``rocklab/``?

    python .ci/coverage_not_slow.py [--json OUT] [--min-percent P] [-- PYTEST ARGS...]

Runs the not-slow selection in this process under coverage.py (``-n0``: serially, so the
measurement needs no subprocess hook; about 1.5 times the selection's serial time), then
prints one row per module of ``rocklab/`` (statements, executed, per cent) and exits 1 if a
module was never executed (not even imported) or, with ``--min-percent``, is below P per cent.
Code run only in a subprocess a test starts (a CLI worker pool, a fresh interpreter) is not
counted, so a figure here is a lower bound; a numba-compiled body counts as executed when
numba compiles it. ``--json OUT`` writes the rows.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    extra: list[str] = []
    if "--" in argv:
        k = argv.index("--")
        argv, extra = argv[:k], argv[k + 1:]
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", type=Path, help="write the per-module rows here")
    ap.add_argument("--min-percent", type=float, default=0.0,
                    help="fail a module executed below this per cent (default 0: never run)")
    args = ap.parse_args(argv)

    import coverage
    import pytest

    os.chdir(ROOT)
    data = Path(tempfile.mkdtemp(prefix="rocklab_cov_")) / ".coverage"
    cov = coverage.Coverage(data_file=str(data), source=[str(ROOT / "rocklab")], branch=False)
    cov.start()
    try:
        code = pytest.main(["-m", "not slow", "-n0", "-q", "-p", "no:cacheprovider", *extra])
    finally:
        cov.stop()
        cov.save()
    if code not in (0, 5):
        print(f"pytest exited {int(code)}: the coverage below is of a failing run", file=sys.stderr)

    measured = {Path(f).resolve(): f for f in cov.get_data().measured_files()}
    rows = []
    for path in sorted((ROOT / "rocklab").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if "/yade_side/" in rel:  # run by YADE's own interpreter, never by rocklab's
            continue
        _, statements, _, missing, _ = cov.analysis2(str(path))
        n, miss = len(statements), len(missing)
        ran = path.resolve() in measured and (n == 0 or miss < n)
        pct = 100.0 * (n - miss) / n if n else 100.0
        rows.append({"module": rel, "statements": n, "executed": n - miss,
                     "percent": round(pct, 1), "run": bool(ran)})
    width = max(len(r["module"]) for r in rows)
    print(f"\n{'module':<{width}}  stmts  run   %")
    for r in rows:
        flag = "" if r["run"] and r["percent"] >= args.min_percent else "  <-- "
        flag += "" if r["run"] else "never executed"
        if r["run"] and r["percent"] < args.min_percent:
            flag += f"below {args.min_percent:g} %"
        print(f"{r['module']:<{width}}  {r['statements']:5d}  {r['executed']:4d}  "
              f"{r['percent']:5.1f}{flag}")
    bad = [r for r in rows if not r["run"] or r["percent"] < args.min_percent]
    total_n = sum(r["statements"] for r in rows)
    total_x = sum(r["executed"] for r in rows)
    print(f"\n{len(rows)} modules, {total_x}/{total_n} statements executed "
          f"({100.0 * total_x / max(total_n, 1):.1f} %); {len(bad)} below the bar")
    if args.json:
        args.json.write_text(json.dumps({"pytest_exit": int(code), "rows": rows}, indent=1) + "\n")
    return 1 if bad or code not in (0, 5) else 0


if __name__ == "__main__":
    raise SystemExit(main())
