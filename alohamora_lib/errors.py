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
