"""Goal-modality adapters."""
