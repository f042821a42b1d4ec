"""The one exception family for problems with the user's data."""


class AlohamoraDataError(ValueError):
    """A data file or an input array is missing, malformed or inconsistent.

    The message names the file (when there is one), what is wrong and what
    was expected. The command line prints it as one line and exits with 2.
    """


class DataRepairWarning(UserWarning):
    """The data needed a repair (frames dropped, matrices re-orthonormalised); the text says how much."""


class DataRootWarning(UserWarning):
    """The data folder asked for (``$ALOHAMORA_DATA``, ``data/course/``) is not usable: the default data is used."""


class ImplausibleDataWarning(UserWarning):
    """The data is physically possible but unlikely (a rate past any MEMS gyro's range): probably wrong units."""


def printable(text: str, stream=None) -> str:
    """``text`` safe to print to ``stream`` (default stdout): bytes it cannot encode become ``\\xNN`` escapes.

    Paths whose bytes are not UTF-8 reach Python as lone surrogates; printing them as they are raises.
    """
    import sys

    encoding = getattr(stream or sys.stdout, "encoding", None) or "utf-8"
    raw = text.encode("utf-8", "surrogateescape")  # a path's undecodable bytes back as bytes ...
    shown = raw.decode("utf-8", "backslashreplace")  # ... shown as \xNN escapes
    return shown.encode(encoding, "backslashreplace").decode(encoding, "replace")
