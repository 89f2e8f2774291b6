"""The one error of ``worlds import``."""
from __future__ import annotations

from ..occupancy import WorldFileError


class WorldImportError(WorldFileError):
    """A world or map cannot be imported; the message names the file and the reason."""
