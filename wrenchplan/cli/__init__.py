"""The ``wrenchplan`` command line: one command per module, the group in ``main``."""
