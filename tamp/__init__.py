"""Composition root: the `tamp` command line and the plan-and-execute pipeline."""
__version__ = "0.1.0"
