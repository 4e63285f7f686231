"""The package version (one place; ``aris_ctl.__version__`` re-exports it)."""

__version__ = "0.1.0"
