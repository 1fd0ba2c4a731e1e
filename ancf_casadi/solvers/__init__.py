"""Solvers: statics (IPOPT, Newton)."""
