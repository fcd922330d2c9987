"""The command line the seeded Monte-Carlo scripts of this folder share:

    python -m validation.diagnosis.<script> run [--draws N]   # the raw JSON
    python -m validation.diagnosis.<script> report            # the .md from the raw JSON

``run`` writes the raw file and then reports, as ``report`` alone does (used by
``lr_calibration.py`` and ``curvature_bound.py``).
"""
from __future__ import annotations

import argparse
from typing import Callable


def main(doc: str, run: Callable[[int], object], report: Callable[[], str], draws: int) -> None:
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--draws", type=int, default=draws)
    sub.add_parser("report")
    args = ap.parse_args()
    if args.cmd == "run":
        run(args.draws)
    print(report())
