"""Long-horizon navigation: topological maps of image subgoals, localised and planned with ViNT's distance head."""
