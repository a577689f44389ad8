"""oceanboat: realistic images and animations of the sea with a sailing boat, on Mitsuba 3."""

from oceanboat._version import __version__

__all__ = ["__version__"]
