"""How the lessons show the library's warnings: one short line each, in the cell's output.

A warning raised inside a notebook cell is echoed by the kernel with its temporary file
path and source line, in a stderr box. The lessons mean to show repair warnings (they are
loud on purpose), so they run the code inside :func:`show_warnings`, which prints each
warning as ``warning: <message>`` instead, with file paths shortened to the file's name;
``show_warnings(category, quiet=True)`` is the one way a lesson silences a repair it has
already shown (or shows later), so every lesson handles warnings with the same words.
"""
from __future__ import annotations

import re
import warnings
from collections import Counter
from contextlib import contextmanager

_PATH = re.compile(r"(?<![^\s'\"(\[])(?:[A-Za-z]:)?(?:[\\/][^\s\\/:()]+)+[\\/]([^\s\\/:()]+)")


def one_line(message: str) -> str:
    """``message`` on one line, with absolute file paths cut to the file's name (``rad/s|deg/s`` is no path)."""
    return " ".join(_PATH.sub(r"\1", str(message)).split())


@contextmanager
def show_warnings(category: type[Warning] = Warning, prefix: str = "warning: ", quiet: bool = False):
    """Catch the warnings of ``category`` raised inside the block and print each once, as one line.

    Repeated identical warnings are printed once with their count (``(3 times)``); with
    ``quiet`` they are caught and not printed. Warnings of other categories pass through
    unchanged. Yields the list of caught warnings.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", category)
        try:
            yield caught
        finally:
            counts = Counter()
            for w in caught:
                if issubclass(w.category, category):
                    counts[one_line(w.message)] += 1
            for text, n in counts.items():
                if not quiet:
                    print(f"{prefix}{text}" + (f" ({n} times)" if n > 1 else ""))
    for w in caught:
        if not issubclass(w.category, category):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
