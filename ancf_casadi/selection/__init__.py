"""ancf_casadi.selection."""
