"""dualspin: nonlinear angular motion of dual-spin rockets in wind."""

__version__ = "0.1.0"
