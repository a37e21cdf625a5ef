"""The package's version: the one module every layer may read it from."""
__version__ = "0.1.0"
