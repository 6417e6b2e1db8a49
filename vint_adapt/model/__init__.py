"""The ViNT backbone: model, encoders, fast kernels, feature cache."""
