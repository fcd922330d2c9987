"""The main job's calibration steps (``steps.py``: extract a run, render steps.md)."""
