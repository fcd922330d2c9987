"""Cross-checks of the rocklab engine against other DEM codes.

:mod:`rocklab.crosscheck.yade` -- against YADE 2023.02a (``rocklab validate yade``).
:mod:`rocklab.crosscheck.manifest` -- every committed validation report re-rendered from its raw
files and compared (``rocklab validate all``, ``validation/manifest.yaml``).
"""
