"""The validation spine: the scripts that re-make every committed report from its raw files.

Each report script is a module run from the repository root, ``python -m
validation.<folder>.<script> ...`` (its docstring gives the arguments); ``validation/manifest.yaml``
lists every report with the command that re-renders it, and :mod:`validation.manifest` checks
them (``rocklab validate all``). Helpers the scripts share live in :mod:`validation.report`
(formatting and writing a report) and :mod:`validation.materials` (the materials they simulate).
"""
