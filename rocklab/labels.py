"""How tables name quantities: each property with its unit, each micro-parameter as the paper
writes it. The one mapping (the CLI's tables, ``rocklab show``, the regression's terms).

Keys stay what files and JSON use (``ucs_mpa``, ``UCS_MPa``, ``Ec_GPa``); only what is printed
for a reader goes through here. Standard library only (``rocklab --help`` stays fast).

>>> label("ucs_mpa"), label("poisson"), label("friction_angle_deg"), label("peak_stress_mpa")
('UCS [MPa]', 'ν [-]', 'θ [°]', 'peak_stress_mpa [MPa]')
>>> term_label("np.log(Ec_GPa)"), term_label("lambda"), term_label("I(phi_bond_deg ** 2)")
('ln(E_c)', 'λ', 'φ̄²')
"""
from __future__ import annotations

import re

__all__ = ["PROPERTIES", "SYMBOLS", "label", "symbol", "unit", "term_label", "formula_label"]

#: macro-properties: (data-set key, the paper's Table 5 column, symbol, unit)
_MACRO = (("ucs_mpa", "UCS_MPa", "UCS", "MPa"), ("tensile_strength_mpa", "TS_MPa", "TS", "MPa"),
          ("young_gpa", "E_GPa", "E", "GPa"), ("poisson", "nu", "ν", "-"),
          ("friction_angle_deg", "theta_deg", "θ", "°"), ("cohesion_mpa", "C_MPa", "C", "MPa"))
#: macro-properties: (symbol, unit), under the data-set keys and the paper's Table 5 columns
PROPERTIES: dict[str, tuple[str, str]] = {
    **{key: (sym, unit) for key, _, sym, unit in _MACRO},
    **{column: (sym, unit) for _, column, sym, unit in _MACRO},
}

#: micro-parameters as Dang et al. (2021) write them: (Table 4 / Table 5 column, spec field,
#: symbol, unit)
_MICRO = (
    ("Ec_GPa", "emod_gpa", "E_c", "GPa"), ("Ec_bond_GPa", "pb_emod_gpa", "Ē_c", "GPa"),
    ("kn_ks", "kratio", "k_n/k_s", "-"), ("kn_ks_bond", "pb_kratio", "k̄_n/k̄_s", "-"),
    ("sigma_c_bond_MPa", "pb_tensile_mpa", "σ̄_c", "MPa"), ("K_sigma", "strength_ratio", "K_σ", "-"),
    ("mu", "friction", "μ", "-"), ("phi_bond_deg", "pb_friction_angle_deg", "φ̄", "°"),
    ("lambda", "pb_radius_multiplier", "λ", "-"),
)
#: micro-parameters by table column and by spec field: (symbol, unit)
SYMBOLS: dict[str, tuple[str, str]] = {
    **{key: (sym, unit) for column, field, sym, unit in _MICRO for key in (column, field)},
    # the flat joint's (Potyondy 2012, as the plugin's fields name them) and the genesis's
    "fj_tensile_mpa": ("σ_c", "MPa"), "fj_cohesion_mpa": ("c", "MPa"),
    "fj_friction_angle_deg": ("φ", "°"), "fj_radius_multiplier": ("λ", "-"),
    "fj_elements": ("N_r", "-"), "slit_fraction": ("φ_S", "-"),
    "installation_gap_ratio": ("g_ratio", "-"),
}

# a key's unit by its suffix (rocklab's "unit in the name" convention), longest first
_SUFFIX_UNITS = (
    ("_kn_per_m", "kN/m"), ("_kg_m3", "kg/m³"), ("_m_s2", "m/s²"), ("_rad_s", "rad/s"),
    ("_m_s", "m/s"), ("_mpa", "MPa"), ("_gpa", "GPa"), ("_kpa", "kPa"), ("_pa", "Pa"),
    ("_kn", "kN"), ("_nm", "N m"), ("_n", "N"), ("_kj", "kJ"), ("_j", "J"), ("_ms", "ms"),
    ("_s", "s"), ("_mm", "mm"), ("_m2", "m²"), ("_m", "m"), ("_deg", "°"), ("_rad", "rad"),
)
_DIMENSIONLESS = ("strain", "poisson", "ratio", "fraction", "porosity", "imbalance", "mode",
                  "count", "step", "index", "slope", "m_i", "localization")


def unit(key: str) -> str:
    """The unit printed for a key: ``MPa``, ``°``, ``-`` (dimensionless), ``""`` (unknown)."""
    if key in PROPERTIES:
        return PROPERTIES[key][1]
    if key in SYMBOLS:
        return SYMBOLS[key][1]
    k = key.lower()
    for tail in ("_post_peak", "_pre_peak", "_prepeak"):  # a qualifier after the unit
        k = k.removesuffix(tail)
    for suffix, u in _SUFFIX_UNITS:
        if k.endswith(suffix):
            return u
    base = k.rsplit("/", 1)[-1]
    if base.startswith("n_") or any(w in base for w in _DIMENSIONLESS):
        return "-"
    return ""


def symbol(key: str) -> str:
    """The symbol of a property or micro-parameter (``UCS``, ``E_c``, ``λ``), else the key."""
    if key in PROPERTIES:
        return PROPERTIES[key][0]
    if key in SYMBOLS:
        return SYMBOLS[key][0]
    return key


def label(key: str) -> str:
    """A table's name for a key: its symbol with its unit, ``UCS [MPa]``; an unknown key with
    the unit its suffix names (``peak_stress_mpa [MPa]``), or bare."""
    u = unit(key)
    return f"{symbol(key)} [{u}]" if u else symbol(key)


_SQUARE = re.compile(r"^I\((.+) \*\* 2\)$")
_FUNC = re.compile(r"^np\.(log|log10)\((.+)\)$")


def term_label(term: str) -> str:
    """A regression term as the paper writes it: ``np.log(Ec_GPa)`` -> ``ln(E_c)``,
    ``np.log10(x)`` -> ``log10(x)``, ``I(phi_bond_deg ** 2)`` -> ``φ̄²``, ``lambda`` -> ``λ``;
    ``Intercept`` stays."""
    term = term.strip()
    m = _SQUARE.match(term)
    if m:
        return f"{symbol(_unquote(m.group(1)))}²"
    m = _FUNC.match(term)
    if m:
        fn = "ln" if m.group(1) == "log" else "log10"
        return f"{fn}({symbol(_unquote(m.group(2)))})"
    return symbol(_unquote(term))


def _unquote(name: str) -> str:
    m = re.fullmatch(r"""Q\(["'](.+)["']\)""", name.strip())
    return m.group(1) if m else name.strip()


def formula_label(response: str, terms: list[str]) -> str:
    """``UCS ~ σ̄_c + λ``: a fitted relation in the paper's symbols (no patsy quoting)."""
    rhs = " + ".join(term_label(t) for t in terms if t != "Intercept") or "1"
    return f"{symbol(response)} ~ {rhs}"
