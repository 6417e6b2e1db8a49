"""vint_adapt."""
