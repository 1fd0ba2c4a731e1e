"""ancf_casadi.assembly."""
