"""Where the tests find data: the generated default data and, when present, the real course data."""
import os
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DEFAULT_DATA = REPO / "data"


def course_data_root():
    """The real course data: ``$ALOHAMORA_DATA``, or ``data/course/`` (or a folder in it)."""
    drop = DEFAULT_DATA / "course"
    candidates = [os.environ.get("ALOHAMORA_DATA"), drop,
                  *(sorted(p for p in drop.iterdir() if p.is_dir()) if drop.is_dir() else [])]
    for c in candidates:
        if c and (Path(c) / "Train" / "Vicon").is_dir() and Path(c).resolve() != DEFAULT_DATA.resolve():
            return Path(c)
    return None
