"""``rocklab analyze`` sub-app (rocklab.cli.analyze) through typer's CliRunner."""
import json

import numpy as np
import pandas as pd
import pytest

from rocklab.cli.analyze import analyze_app
from rocklab.study.design import PAPER_FACTORS, PAPER_TABLE5_CSV

T5 = str(PAPER_TABLE5_CSV)
RESPONSES = ["UCS_MPa", "TS_MPa", "E_GPa", "nu", "theta_deg", "C_MPa"]


@pytest.fixture(autouse=True)
def _need_table5():
    if not PAPER_TABLE5_CSV.exists():
        pytest.skip(f"reference data {PAPER_TABLE5_CSV} not available")


@pytest.mark.slow
def test_anova_defaults_json_and_figure(tmp_path, cli):
    out, fig = tmp_path / "anova.json", tmp_path / "f.png"
    res = cli.invoke(analyze_app, ["anova", T5, "--json", str(out), "--figure", str(fig)])
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert set(data) == {"responses", "alpha", "method"} and data["alpha"] == 0.05
    assert list(data["responses"]) == RESPONSES                       # inferred responses
    assert list(data["responses"]["UCS_MPa"]["factors"]) == list(PAPER_FACTORS)  # inferred factors
    sig = {r: {f for f, v in body["factors"].items() if v["significant"]}
           for r, body in data["responses"].items()}
    assert sig["UCS_MPa"] == {"sigma_c_bond_MPa", "lambda"}
    assert sig["E_GPa"] == {"Ec_GPa", "Ec_bond_GPa", "lambda"}
    np.testing.assert_allclose(data["responses"]["TS_MPa"]["factors"]["sigma_c_bond_MPa"]["F"],
                               14.2977, rtol=1e-5)
    assert fig.exists() and fig.with_suffix(".svg").exists()
    assert "ANOVA of C [MPa] (C_MPa)" in res.stdout and "sigma_c_bond_MPa" in res.stdout
    assert "σ̄_c" in res.stdout  # the factor as the paper writes it, beside its column
    assert f"wrote {fig} and {fig.with_suffix('.svg')}" in res.stdout.replace("\n", "")
    assert res.stderr == ""


def test_anova_explicit_columns_and_alpha(tmp_path, cli):
    out = tmp_path / "a.json"
    res = cli.invoke(analyze_app, ["anova", T5, "--factors", "Ec_GPa, Ec_bond_GPa,lambda",
                                   "--responses", "E_GPa", "--alpha", "0.01", "--json", str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert data["alpha"] == 0.01 and list(data["responses"]) == ["E_GPa"]
    facs = data["responses"]["E_GPa"]["factors"]
    assert list(facs) == ["Ec_GPa", "Ec_bond_GPa", "lambda"]
    # three factors only: the residual pools 6 factors, f_e = 31 - 9 = 22
    assert all(v["significant"] for v in facs.values())
    np.testing.assert_allclose(facs["Ec_bond_GPa"]["ss"], 4039.6910, rtol=1e-7)  # SS unchanged


def test_regression_json(tmp_path, cli):
    out = tmp_path / "r.json"
    res = cli.invoke(analyze_app, ["regression", T5, "--responses", "UCS_MPa,TS_MPa",
                                   "--json", str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    ucs = data["responses"]["UCS_MPa"]
    np.testing.assert_allclose([ucs["terms"][t] for t in ("Intercept", "sigma_c_bond_MPa", "lambda")],
                               [-127.85, 2.116531, 141.15188], rtol=1e-5)     # eq. (11)
    assert ucs["formula"] == 'UCS_MPa ~ sigma_c_bond_MPa + Q("lambda")'
    assert data["criterion"] == "bic"
    assert "regression of TS [MPa] (TS_MPa)" in res.stdout
    # terms as the paper writes them, not patsy's quoting
    assert "λ" in res.stdout and "σ̄_c" in res.stdout and 'Q("lambda")' not in res.stdout
    assert "UCS ~ σ̄_c + λ" in res.stdout


def test_regression_all_factors_aic(tmp_path, cli):
    out = tmp_path / "r.json"
    res = cli.invoke(analyze_app, ["regression", T5, "--responses", "UCS_MPa", "--all-factors",
                                   "--criterion", "aic", "--json", str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert data["significant_only"] is False and data["criterion"] == "aic"
    assert len(data["responses"]["UCS_MPa"]["candidates"]) == 9


def test_missing_file_exits_2(cli):
    res = cli.invoke(analyze_app, ["anova", "no/such/table.csv"])
    assert res.exit_code == 2
    assert "no/such/table.csv" in res.stderr and "not found" in res.stderr
    assert res.stdout == ""


def test_unknown_column_exits_2(cli):
    res = cli.invoke(analyze_app, ["anova", T5, "--factors", "Ec_GPa,sigma_c"])
    assert res.exit_code == 2
    assert "'sigma_c'" in res.stderr and T5 in res.stderr
    res = cli.invoke(analyze_app, ["regression", T5, "--responses", "UCS"])
    assert res.exit_code == 2 and "'UCS'" in res.stderr


def test_non_numeric_column_exits_2(tmp_path, cli):
    t = pd.read_csv(PAPER_TABLE5_CSV)
    t["operator"] = ["alice", "bob"] * 16
    path = tmp_path / "labelled.csv"
    t.to_csv(path, index=False)
    res = cli.invoke(analyze_app, ["anova", str(path), "--responses", "operator"])
    assert res.exit_code == 2
    assert "'operator'" in res.stderr and "not numeric" in res.stderr and str(path) in res.stderr
    res = cli.invoke(analyze_app, ["regression", str(path), "--factors", "operator,mu",
                                   "--responses", "UCS_MPa"])
    assert res.exit_code == 2 and "'operator'" in res.stderr


def test_bad_options_and_bad_csv_exit_2(tmp_path, cli):
    res = cli.invoke(analyze_app, ["anova", T5, "--alpha", "1.5"])
    assert res.exit_code == 2 and "alpha" in res.stderr
    res = cli.invoke(analyze_app, ["regression", T5, "--criterion", "r2"])
    assert res.exit_code == 2 and "criterion" in res.stderr
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    res = cli.invoke(analyze_app, ["anova", str(empty)])
    assert res.exit_code == 2 and str(empty) in res.stderr


def test_saturated_model_exits_2(tmp_path, cli):
    t = pd.read_csv(PAPER_TABLE5_CSV).iloc[:16]   # 16 runs cannot carry 9 x 3 factor df
    path = tmp_path / "half.csv"
    t.to_csv(path, index=False)
    res = cli.invoke(analyze_app, ["anova", str(path), "--responses", "UCS_MPa"])
    assert res.exit_code == 2 and "saturated" in res.stderr


def test_anova_figure_without_a_suffix_names_the_files_it_writes(tmp_path, cli):
    fig = tmp_path / "fstats"
    res = cli.invoke(analyze_app, ["anova", T5, "--responses", "UCS_MPa", "--figure", str(fig)])
    assert res.exit_code == 0, res.output
    png, svg = tmp_path / "fstats.png", tmp_path / "fstats.svg"
    assert png.is_file() and svg.is_file() and not fig.exists()
    text = res.stdout.replace("\n", "")
    assert f"wrote {png} and {svg}" in text


def test_regression_prints_terms_as_the_paper_writes_them(tmp_path, cli):
    from rocklab.labels import formula_label, term_label

    assert term_label("np.log(Ec_GPa)") == "ln(E_c)"
    assert term_label("np.log10(kn_ks_bond)") == "log10(k̄_n/k̄_s)"
    assert term_label("I(phi_bond_deg ** 2)") == "φ̄²"
    assert term_label('Q("lambda")') == "λ" and term_label("my_col") == "my_col"
    assert formula_label("nu", ["Intercept", "np.log(Ec_GPa)", "np.log(kn_ks)"]) == \
        "ν ~ ln(E_c) + ln(k_n/k_s)"
    res = cli.invoke(analyze_app, ["regression", T5, "--responses", "nu"])
    assert res.exit_code == 0, res.output
    assert "np.log" not in res.stdout and "ln(" in res.stdout
