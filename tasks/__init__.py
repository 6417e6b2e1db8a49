"""Task specifications."""
