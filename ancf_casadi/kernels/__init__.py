"""ancf_casadi.kernels."""
