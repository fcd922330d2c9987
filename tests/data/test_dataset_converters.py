"""The bundled data sets' converters (``rocklab/data/datasets/*/convert.py`` and the shared
``ngc_ucar``) still write the committed ``dataset.yaml`` byte for byte from ``original/``, and
``python -m rocklab.cli`` starts the CLI. Run in the not-slow selection, so it reaches these
modules too (``.ci/coverage_not_slow.py``)."""
from __future__ import annotations

import importlib
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from rocklab.data.datasets import ngc_ucar

DATASETS = Path(ngc_ucar.__file__).resolve().parent


@pytest.mark.parametrize("name", ["carrara_marble", "dunnville_sandstone"])
def test_converter_writes_the_committed_dataset(name, tmp_path, capsys):
    importlib.import_module(f"rocklab.data.datasets.{name}.convert")  # the module's entry
    src = DATASETS / name
    shutil.copytree(src / "original", tmp_path / "original")
    entry = dict(ngc_ucar.DATASETS[name])  # what ``convert.py`` hands to ngc_ucar.main
    ngc_ucar.convert(str(tmp_path), entry.pop("original"), **entry)
    assert (tmp_path / "dataset.yaml").read_bytes() == (src / "dataset.yaml").read_bytes()
    assert capsys.readouterr().out  # the diagnostics NOTES.md quotes


def test_python_m_rocklab_cli_prints_the_version():
    res = subprocess.run([sys.executable, "-m", "rocklab.cli", "--version"], capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    import rocklab

    assert rocklab.__version__ in res.stdout
