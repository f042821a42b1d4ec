"""The one exception family for problems with the user's data."""


class AlohamoraDataError(ValueError):
    """A data file or an input array is missing, malformed or inconsistent.

    The message names the file (when there is one), what is wrong and what
    was expected, on one line: a newline or a control character in it (a path's)
    is escaped (:func:`escaped`). The command line prints it and exits with 2.
    """

    def __init__(self, *args):
        super().__init__(*(escaped(a) if isinstance(a, str) else a for a in args))


class DataRepairWarning(UserWarning):
    """The data needed a repair (frames dropped, matrices re-orthonormalised); the text says how much."""


class DataRootWarning(UserWarning):
    """The data folder asked for (``$ALOHAMORA_DATA``, ``data/course/``) is not usable: the default data is used."""


class ImplausibleDataWarning(UserWarning):
    """The data is physically possible but unlikely (a rate past any MEMS gyro's range): probably wrong units."""


class ShortRecordingWarning(UserWarning):
    """The recording is too short for the estimators to settle: its attitudes are computed, but poorly."""


def printable(text: str, stream=None) -> str:
    """``text`` safe to print to ``stream`` (default stdout): bytes it cannot encode become ``\\xNN`` escapes.

    Paths whose bytes are not UTF-8 reach Python as lone surrogates; printing them as they are raises.
    """
    import sys

    encoding = getattr(stream or sys.stdout, "encoding", None) or "utf-8"
    raw = text.encode("utf-8", "surrogateescape")  # a path's undecodable bytes back as bytes ...
    shown = raw.decode("utf-8", "backslashreplace")  # ... shown as \xNN escapes
    return shown.encode(encoding, "backslashreplace").decode(encoding, "replace")


#: Characters that would break a one-line message or act on a terminal: C0 and C1 controls, DEL, line separators.
_ODD = {c: f"\\x{c:02x}" for c in [*range(32), 127, *range(0x80, 0xa0)]} | {
    ord("\n"): "\\n", ord("\r"): "\\r", ord("\t"): "\\t", 0x2028: "\\u2028", 0x2029: "\\u2029"}


def escaped(text: str) -> str:
    """``text`` on one line: newlines, tabs, escape sequences and other control characters as ``\\n``, ``\\x1b``."""
    return str(text).translate(_ODD)


def clipped(value, limit: int = 60) -> str:
    """``value`` as text on one line (:func:`escaped`), cut to ``limit`` characters with its length said."""
    text = escaped(value)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text):,} characters)"
