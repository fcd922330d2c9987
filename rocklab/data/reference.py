"""Reference data shipped with rocklab: the paper's tables and the Barun dolomite data set."""
from __future__ import annotations

from importlib.resources import files
from pathlib import Path

import pandas as pd

PAPER_TABLES = {
    "table1": "dang2021_table1_barun_dolomite.csv",
    "table3": "dang2021_table3_model_geometry.csv",
    "table4": "dang2021_table4_factor_levels.csv",
    "table5": "dang2021_table5_orthogonal_L32.csv",
    "table6": "dang2021_table6_calibration_steps.csv",
    "table7": "dang2021_table7_actual_vs_simulated.csv",
}


def paper_table_path(name: str) -> Path:
    """Path of one of Dang et al. (2021)'s tables (``table1``, ``table3`` ... ``table7``)."""
    if name not in PAPER_TABLES:
        raise KeyError(f"unknown paper table {name!r}; available: {', '.join(PAPER_TABLES)}")
    return Path(str(files("rocklab.data") / "paper" / PAPER_TABLES[name]))


def paper_table(name: str) -> pd.DataFrame:
    return pd.read_csv(paper_table_path(name))


def barun_dataset_path() -> Path:
    """The Barun dolomite measured data set (Dang et al. 2021, Table 1)."""
    return Path(str(files("rocklab.data") / "datasets" / "barun_dolomite"))


#: the measured data sets shipped with rocklab (folders of rocklab/data/datasets/)
BUNDLED_DATASETS = ("barun_dolomite", "carrara_marble", "dunnville_sandstone")


def bundled_dataset_path(name: str) -> Path:
    """The folder of a bundled data set (:data:`BUNDLED_DATASETS`): Barun dolomite (Dang et
    al. 2021 Table 1), Carrara marble and Dunnville sandstone (MIT triaxial peaks)."""
    if name not in BUNDLED_DATASETS:
        raise KeyError(f"unknown data set {name!r}; bundled: {', '.join(BUNDLED_DATASETS)}")
    return Path(str(files("rocklab.data") / "datasets" / name))
