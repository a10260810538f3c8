"""Deprecated location of the contact wrench set: see :mod:`wrenchplan.contacts`."""

from .contacts.base import tangent_basis  # noqa: F401
