"""Reproductions of Dang et al. 2021: ANOVA, the reference runs, genesis and the gaps."""
