"""Training: Lightning module, data module, model building, loss and metrics."""
