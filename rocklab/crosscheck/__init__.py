"""Cross-checks of the rocklab engine against other DEM codes.

:mod:`rocklab.crosscheck.yade` -- against YADE 2023.02a (``rocklab validate yade``).

The staleness check of the committed reports (``rocklab validate all``) is a checkout's, not the
package's: its runner is ``validation/manifest.py``, beside the manifest it reads.
"""
