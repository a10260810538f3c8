"""The package version (also ``project.version`` in pyproject.toml): a leaf module, so that
what records it in an output (``io.solution_file``, ``io.unreachable_file``) imports neither
the package's ``__init__`` nor, through its lazy public API, ``api``."""

__version__ = "0.2.0"
