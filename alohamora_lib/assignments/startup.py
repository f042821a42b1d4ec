"""What the classroom commands do first in each of their processes: :func:`skip_iri_parser`."""
import sys


def skip_iri_parser() -> None:
    """Leave rfc3987_syntax out of this process, before nbformat is first imported here.

    jsonschema, under nbformat, imports rfc3987_syntax when it is installed, and that builds a parser for about
    5 s at every import (measured: reading and validating a lesson takes 6.3 s with it, 1.2 s without): 5 s per
    grading process. nbformat checks no IRI formats, so the grader's processes go without it (jsonschema skips
    what it cannot import). Called by the commands, never at import; the sandbox's worker, which does not import
    the library, does the same in its own process.
    """
    sys.modules.setdefault("rfc3987_syntax", None)
