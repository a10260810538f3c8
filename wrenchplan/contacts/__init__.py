"""Contact kinds of the support hand, by task-file name (``contact.type``).

Adding a kind: one new module with a :class:`~.base.ContactModel` subclass, plus one line
in :data:`KINDS`. Nothing else in wrenchplan names a kind.
"""

from __future__ import annotations

from typing import Dict, Type

from .base import ContactModel, tangent_basis
from .bilateral import BilateralContact
from .friction import FrictionContact
from .unilateral import UnilateralContact

KINDS: Dict[str, Type[ContactModel]] = {
    BilateralContact.type: BilateralContact,
    FrictionContact.type: FrictionContact,
    UnilateralContact.type: UnilateralContact,
}


def register_contact_kind(cls: Type[ContactModel]) -> Type[ContactModel]:
    """Register a further kind (e.g. from a plugin or a test); returns ``cls``."""
    KINDS[cls.type] = cls
    return cls


__all__ = ["ContactModel", "BilateralContact", "FrictionContact", "UnilateralContact", "KINDS",
           "register_contact_kind", "tangent_basis"]
