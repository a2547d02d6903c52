"""Physics: equations of motion assembled from descriptions (right-hand sides, coefficients)."""
