"""The installed version of quadsym."""

__all__ = ["__version__"]

#: The package version (as in pyproject.toml; tests/test_packaging.py checks they agree).
__version__ = "0.1.0"
