"""Numerics: Floquet theory, time integration and the compiled kernels behind them."""
