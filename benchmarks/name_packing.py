"""Name the packing of a throughput record as this repository sees it.

``engine_throughput.py`` records the packing path relative to the tree it ran in; a run in
another worktree (a base commit's, under /tmp) would otherwise record a path of that machine.

    python -m benchmarks.name_packing RECORD.json PACKING_RELATIVE_TO_THE_REPOSITORY
"""
from __future__ import annotations

import json
import sys


def main(argv: list[str]) -> None:
    path, packing = argv
    with open(path) as fh:
        doc = json.load(fh)
    doc["setup"]["packing"] = packing
    with open(path, "w") as fh:
        json.dump(doc, fh)


if __name__ == "__main__":
    main(sys.argv[1:])
