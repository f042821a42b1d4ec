"""Graded notebooks kept beside the scores file, so that grading again runs only what changed.

``grade --json scores.json`` keeps each graded notebook's result in ``scores.json.graded/``. Grading
again into the same scores file (new hand grades, one student's resubmission) reuses a kept result
instead of running the notebook again when the submission, the lesson's source notebook (its code and its
points: not its text, so the repository's lessons and a built course's ``source/`` agree), the checks,
the data folder, the student and the limits are all the same (wherever the file now is). Hand grades are applied after,
never kept here, so a new CSV needs no run. Only runs that ended cleanly are kept (no crash, no time
limit reached: those may have been the machine's fault); ``--rerun`` ignores what is kept.
"""
from __future__ import annotations

import gzip
import hashlib
import json
import os
from pathlib import Path


def folder(json_out) -> Path:
    """Where the graded results of the scores file ``json_out`` are kept."""
    json_out = Path(json_out)
    return json_out.with_name(json_out.name + ".graded")


def _graded_part(source: Path) -> str:
    """The source notebook's code cells and nbgrader metadata (points, ids), as text: what its grades depend on.

    Its markdown is left out: a built course's ``source/`` differs from the repository's lessons only
    there (the links between the lessons), and grading against either gives the same points."""
    cells = json.loads(source.read_text(encoding="utf-8")).get("cells", [])

    def text(cell):
        code = cell.get("source", "")
        return "".join(code) if cell.get("cell_type") == "code" else ""
    return json.dumps([[text(c), c.get("metadata", {}).get("nbgrader")] for c in cells], sort_keys=True)


def _package_texts(package: Path) -> list[str]:
    """Each module of ``package`` (the checks), by name then text: changing any of them changes the grades."""
    return [f"{p.name}\n{p.read_text(encoding='utf-8')}" for p in sorted(package.glob("*.py"))]


def fingerprint(job: dict) -> str:
    """What a grading job's result depends on, as one hash: the submission's text (not where it is), the source's
    code and points, the checks, the data folder, the student, the lesson and the limits."""
    from .. import __version__, checks

    h = hashlib.sha256()
    parts = (job["notebook"], _graded_part(Path(job["source"])), *_package_texts(Path(checks.__file__).parent),
             __version__, job["data"], job["result"]["student"], str(job["result"]["lesson"]),
             str(job["cell_timeout"]), str(job["notebook_timeout"]), str(job["memory"]))
    for part in parts:
        h.update(part.encode("utf-8", "surrogatepass") + b"\0")
    return h.hexdigest()


def load(where: Path, key: str):
    """The kept ``(result fields, graded notebook)`` of ``key``, or None."""
    try:
        kept = json.loads(gzip.decompress((where / f"{key}.json.gz").read_bytes()))
        return kept["result"], kept["notebook"]
    except (OSError, ValueError, KeyError, TypeError, EOFError):
        return None


def clean(fields: dict) -> bool:
    """Whether a run ended cleanly: no reason, no cell or call stopped by a time limit."""
    texts = list(fields.get("notes", [])) + [e.get("reason", "") for e in fields.get("exercises", [])]
    return not fields.get("reason") and not any("time limit" in t for t in texts)


def store(where: Path, key: str, fields: dict, notebook: str) -> None:
    """Keep a cleanly ended run's result and graded notebook under ``key`` (others are not kept)."""
    if not clean(fields):
        return
    where.mkdir(parents=True, exist_ok=True)
    part = where / f".{key}.part"
    part.write_bytes(gzip.compress(json.dumps({"result": fields, "notebook": notebook}).encode(), compresslevel=3))
    os.replace(part, where / f"{key}.json.gz")
