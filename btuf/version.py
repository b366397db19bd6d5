"""The version of BTUF, in one place (the package, bundles and the CLI read it)."""

__version__ = "0.1.0"
