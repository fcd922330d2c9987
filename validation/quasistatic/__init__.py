"""Quasi-static loading: loading rates, stop rules and the post-peak branch."""
