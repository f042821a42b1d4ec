"""Regenerate the README's lesson figures: execute each lesson and keep its ``readme-figure``.

    python tools/lesson_figures.py --data PATH/TO/course-data

Each lesson tags exactly one code cell ``readme-figure``; its first figure becomes
``docs/img/lesson-NN.png`` (downscaled to 900 px wide) and its text alternative goes into
``docs/img/lesson-figures.json``, which the README's lesson list uses as the image's alt. Then
run ``python tools/nav.py``.
"""
import argparse
import base64
import html
import io
import json
import os
import re
import sys
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from PIL import Image

REPO = Path(__file__).resolve().parent.parent
WIDTH = 900


#: A figure shown by ``show_figure``: ``<img alt="..." src="data:image/png;base64,...">``.
IMG = re.compile(r'<img alt="([^"]*)" src="data:image/png;base64,([^"]+)"')
ALTS = REPO / "docs" / "img" / "lesson-figures.json"


def figure_of(path: Path, data: str) -> tuple[bytes, str]:
    """The PNG and the text alternative of the lesson's ``readme-figure``, the lesson run on ``data``."""
    nb = nbformat.read(path, as_version=4)
    os.environ["ALOHAMORA_DATA"] = data
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
    tagged = [c for c in nb.cells if "readme-figure" in c.get("metadata", {}).get("tags", [])]
    if len(tagged) != 1:
        raise SystemExit(f"{path.name}: needs exactly one cell tagged readme-figure, found {len(tagged)}")
    for out in tagged[0].get("outputs", []):
        found = IMG.search(out.get("data", {}).get("text/html", ""))
        if found:
            return base64.b64decode(found.group(2)), html.unescape(found.group(1))
    raise SystemExit(f"{path.name}: its readme-figure cell shows no figure through show_figure")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="data folder the lessons run on (the course data)")
    parser.add_argument("lessons", nargs="*", help="only these notebooks (default: all)")
    args = parser.parse_args()
    paths = [Path(p).resolve() for p in args.lessons] or sorted((REPO / "notebooks").glob("[0-9][0-9]*-*.ipynb"))
    alts = json.loads(ALTS.read_text()) if ALTS.is_file() else {}
    for path in paths:
        png, alts[path.name.split("-")[0]] = figure_of(path, str(Path(args.data).resolve()))
        image = Image.open(io.BytesIO(png))
        if image.width > WIDTH:
            image = image.resize((WIDTH, round(image.height * WIDTH / image.width)), Image.LANCZOS)
        out = REPO / "docs" / "img" / f"lesson-{path.name.split('-')[0]}.png"
        image.convert("RGB").save(out, optimize=True)
        print(f"{out.relative_to(REPO)}: {image.width}x{image.height}, {out.stat().st_size / 1e3:.0f} kB")
    ALTS.write_text(json.dumps(dict(sorted(alts.items())), indent=1, ensure_ascii=False) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
