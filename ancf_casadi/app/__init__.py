"""ancf_casadi.app."""
