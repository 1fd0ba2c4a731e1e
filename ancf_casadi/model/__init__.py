"""ancf_casadi.model."""
