"""A third-party heading-goal plugin for vint_adapt (the README's "Adding a goal modality" example)."""
