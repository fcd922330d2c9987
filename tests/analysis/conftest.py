"""Fixtures of the analysis tests."""
from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def paper_table5_reach() -> dict:
    """The reach of the paper's PFC2D parallel bonds (Dang et al. 2021, Table 5): UCS/TS
    11.2-30.4, theta 17.9-47.1 deg. The synthetic data sets of the orchestration tests vary
    over that range and are about the other effects, so they give it explicitly (the diagnosis
    itself judges against rocklab's measured reach, checks.family_reach)."""
    from rocklab.analysis.calibration import TABLE5_COLUMNS
    from rocklab.analysis.diagnosis.checks import table_reach
    from rocklab.data.reference import paper_table

    return table_reach(paper_table("table5"), TABLE5_COLUMNS)
