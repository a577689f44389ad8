"""Exceptions raised at oceanboat's boundaries.

Every error that a user can cause is an :class:`OceanboatError`. It carries a
message key and its fields rather than a finished sentence, so that the CLI can
say it in the user's language (:mod:`oceanboat.scene.i18n`); ``str(error)`` gives
the English text.
"""

from __future__ import annotations

from typing import Any

from oceanboat.scene.i18n import translate


class OceanboatError(Exception):
    """Base class of the errors a user can cause (bad input, missing files).

    Parameters
    ----------
    key
        Message key in :data:`oceanboat.scene.i18n.MESSAGES`.
    **fields
        Values substituted into the message.
    """

    def __init__(self, key: str, **fields: Any) -> None:
        self.key = key
        self.fields = fields
        super().__init__(self.message("en"))

    def message(self, lang: str = "en") -> str:
        """The error's text in ``lang`` (``"en"`` or ``"ru"``)."""
        return translate(self.key, lang, **self.fields)


#: ``value`` of a :class:`ParameterError` that has no value to show (an unknown key).
NO_VALUE = object()


class ParameterError(OceanboatError, ValueError):
    """A scene parameter (or a command-line value) is not allowed.

    Parameters
    ----------
    parameter
        Dotted path of the parameter in the scene file, e.g. ``"boat.length"``.
    value
        The value that was given, as the user wrote it; :data:`NO_VALUE` when
        there is none to show (an unknown key): the message is then
        ``parameter: reason``.
    key
        Message key saying what is allowed, e.g. ``"number_range"``.
    **fields
        Fields of that message (``low``, ``high``, ``choices``, ...).
    """

    def __init__(self, parameter: str, value: Any, key: str, **fields: Any) -> None:
        self.parameter = parameter
        self.value = value
        self.reason_key = key
        if value is NO_VALUE:
            self.value = None
            super().__init__("parameter_error_no_value", parameter=parameter,
                             reason=_Reason(key, fields))
        else:
            super().__init__("parameter_error", parameter=parameter, value=value,
                             reason=_Reason(key, fields))


class _Reason:
    """A nested message, translated lazily in the language of its parent."""

    def __init__(self, key: str, fields: dict[str, Any]) -> None:
        self.key = key
        self.fields = fields

    def render(self, lang: str) -> str:
        return translate(self.key, lang, **self.fields)


class SceneFileError(OceanboatError, ValueError):
    """A scene file cannot be read or parsed (missing, not TOML, not UTF-8)."""


class OutputError(OceanboatError, OSError):
    """An output cannot be written (a full disk, a file size limit, a folder in the way).

    An :class:`OSError` too, so callers that catch the system's error still do.
    """


class LLVMNotFoundError(OceanboatError, RuntimeError):
    """No libLLVM that Dr.Jit 1.5 can use was found (see :mod:`oceanboat.rendering.llvm`)."""
