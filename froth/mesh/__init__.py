"""The foam as data: the ``Foam`` arrays, pure geometry, building and checking, the
generators and the lark-free writers. Imports no kernel, language or interpreter."""

from froth.mesh.foam import Foam, T1Event
from froth.mesh.validate import validate

__all__ = ["Foam", "T1Event", "validate"]
