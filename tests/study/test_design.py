"""Experimental designs: orthogonal arrays, factorials, LHS, level mapping (rocklab.study.design)."""
import re

import numpy as np
import pandas as pd
import pytest
from pyDOE3 import get_orthogonal_array

from rocklab.study.design import (
    CATALOGUE, PAPER_FACTORS, apply_levels, check_paper_table5, full_factorial,
    is_strength2_orthogonal, latin_hypercube, list_orthogonal_arrays, orthogonal_array,
    orthogonality_report,
)

TABLE4 = {"Ec_GPa": [5, 15, 25, 35], "Ec_bond_GPa": [5, 15, 25, 35], "kn_ks": [1, 2, 3, 4],
          "kn_ks_bond": [1, 2, 3, 4], "sigma_c_bond_MPa": [25, 45, 65, 85],
          "K_sigma": [0.8, 1.0, 1.2, 1.4], "mu": [0.2, 0.4, 0.6, 0.8],
          "phi_bond_deg": [15, 30, 45, 60], "lambda": [0.6, 0.8, 1.0, 1.2]}


def _claimed_levels(name: str) -> list[int]:
    """'L36(2^11 3^12)' -> [2]*11 + [3]*12."""
    groups = re.findall(r"(\d+)\^(\d+)", name)
    return [int(r) for r, m in groups for _ in range(int(m))]


def test_l32_4_9_is_pydoe3_l32_without_its_two_level_column():
    a = orthogonal_array("L32(4^9)")
    assert a.shape == (32, 9)
    np.testing.assert_array_equal(a, get_orthogonal_array("L32(2^1 4^9)")[:, 1:])
    for j in range(9):
        np.testing.assert_array_equal(np.bincount(a[:, j]), [8, 8, 8, 8])
    # strength 2: each of the 16 level pairs of every column pair appears exactly twice
    for i in range(9):
        for j in range(i + 1, 9):
            np.testing.assert_array_equal(np.bincount(a[:, i] * 4 + a[:, j], minlength=16), [2] * 16)
    assert is_strength2_orthogonal(a)


@pytest.mark.parametrize("name", list_orthogonal_arrays())
def test_catalogue_arrays_are_what_their_names_say(name):
    a = orthogonal_array(name)
    n_runs = int(re.match(r"L(\d+)", name).group(1))
    levels = [len(np.unique(a[:, j])) for j in range(a.shape[1])]
    assert a.shape[0] == n_runs
    assert levels == _claimed_levels(name)
    assert a.min() == 0 and is_strength2_orthogonal(a)


def test_pydoe3_mislabelled_and_broken_arrays_are_corrected():
    # pyDOE3 1.6.2 calls a 13-column three-level array "L27(2^1 3^12)"
    np.testing.assert_array_equal(orthogonal_array("L27(2^1 3^12)"), orthogonal_array("L27(3^13)"))
    assert CATALOGUE["L36(2^11 3^12)"][0] == "L36(3^23)"
    # and its L64(2^31) repeats rows: not orthogonal, so it is refused
    broken = get_orthogonal_array("L64(2^31)")
    assert np.unique(broken, axis=0).shape[0] == 33
    assert not is_strength2_orthogonal(broken)
    with pytest.raises(ValueError, match="not strength-2 orthogonal"):
        orthogonal_array("L64(2^31)")


def test_short_and_unknown_names():
    assert orthogonal_array("L9").shape == (9, 4)
    assert orthogonal_array("l32(4^9)").shape == (32, 9)
    with pytest.raises(ValueError, match="ambiguous"):
        orthogonal_array("L16")
    with pytest.raises(ValueError, match="unknown orthogonal array"):
        orthogonal_array("L7(2^3)")


def test_orthogonality_detects_a_broken_pair():
    a = orthogonal_array("L9(3^4)")
    # swap two codes of column 2 between runs 1 and 2 (same level in column 1): column 2 stays
    # balanced and its pairs with column 1 are unchanged, but its pairs with columns 3 and 4 break
    a[0, 1], a[1, 1] = a[1, 1], a[0, 1]
    np.testing.assert_array_equal(np.bincount(a[:, 1]), [3, 3, 3])
    rep = orthogonality_report(a)
    assert not rep.orthogonal
    assert {(d[0], d[1]) for d in rep.defects} == {("2", "3"), ("2", "4")}
    assert all(d[2] == 0 and d[3] == 2 for d in rep.defects)


def test_full_factorial():
    d = full_factorial([2, 3, 4])
    assert d.shape == (24, 3) and d.dtype.kind == "i"
    assert np.unique(d, axis=0).shape[0] == 24
    np.testing.assert_array_equal(d[:3, 0], [0, 1, 0])  # first column fastest
    assert is_strength2_orthogonal(d)
    with pytest.raises(ValueError):
        full_factorial([])


def test_latin_hypercube_stratifies_and_is_seeded():
    bounds = {"sigma_c_bond_MPa": (25.0, 85.0), "lambda": (0.6, 1.2)}
    s = latin_hypercube(10, bounds, seed=42)
    assert list(s.columns) == ["sigma_c_bond_MPa", "lambda"]
    for name, (lo, hi) in bounds.items():
        strata = np.floor((s[name].to_numpy() - lo) / (hi - lo) * 10).astype(int)
        np.testing.assert_array_equal(np.sort(strata), np.arange(10))  # one point per stratum
    pd.testing.assert_frame_equal(s, latin_hypercube(10, bounds, seed=42))
    assert not np.allclose(s.to_numpy(), latin_hypercube(10, bounds, seed=43).to_numpy())
    assert latin_hypercube(5, [(0, 1), (2, 3)], seed=0).shape == (5, 2)
    with pytest.raises(ValueError, match="upper bound"):
        latin_hypercube(5, {"mu": (0.8, 0.2)})


def test_apply_levels_maps_codes_to_table4_values():
    d = apply_levels("L32(4^9)", TABLE4)
    assert list(d.columns) == list(TABLE4)
    codes = orthogonal_array("L32(4^9)")
    np.testing.assert_allclose(d["sigma_c_bond_MPa"], 25 + 20 * codes[:, 4])   # Table 4: y = 20x + 5
    np.testing.assert_allclose(d["lambda"], 0.6 + 0.2 * codes[:, 8])
    assert is_strength2_orthogonal(d)
    sub = apply_levels(orthogonal_array("L9(3^4)"), {"a": [1, 2, 3], "b": [10, 20, 30]})
    assert sub.shape == (9, 2)


def test_apply_levels_error_messages():
    bad = dict(TABLE4, mu=[0.2, 0.5, 0.8])
    with pytest.raises(ValueError) as exc:
        apply_levels("L32(4^9)", bad)
    assert str(exc.value) == "factor 'mu' has 3 levels but column 7 of L32(4^9) has 4"
    with pytest.raises(ValueError, match="10 factors but L32\\(4\\^9\\) has only 9 columns"):
        apply_levels("L32(4^9)", dict(TABLE4, extra=[1, 2, 3, 4]))
    with pytest.raises(ValueError, match="column 1 of the array has 3"):
        apply_levels(orthogonal_array("L9(3^4)"), {"a": [1, 2]})


def test_paper_table5_is_a_strength2_l32(table5):
    rep = check_paper_table5()
    assert rep.orthogonal and rep.defects == []
    assert rep.n_runs == 32 and rep.levels == (4,) * 9
    assert rep.columns == PAPER_FACTORS
    assert list(table5.columns[1:10]) == list(PAPER_FACTORS)
    for name, values in TABLE4.items():   # uses exactly the Table 4 levels, 8 runs each
        counts = table5[name].value_counts().sort_index()
        np.testing.assert_allclose(counts.index, values)
        assert (counts == 8).all()


def test_check_paper_table5_reports_a_corrupted_copy(table5, tmp_path):
    bad = table5.copy()
    bad.loc[0, "mu"] = 0.4   # run 1: mu 0.2 -> 0.4 breaks balance of mu
    path = tmp_path / "t5.csv"
    bad.to_csv(path, index=False)
    rep = check_paper_table5(path)
    assert not rep.orthogonal
    assert all("mu" in d[:2] for d in rep.defects) and len(rep.defects) == 8
