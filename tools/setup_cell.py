"""Insert or update the setup cell of every notebook, and the README's links to Binder and Colab.

    python tools/setup_cell.py           # write them
    python tools/setup_cell.py --check   # exit 1 if a notebook or the README is out of date

The setup cell is each notebook's first code cell, tagged ``setup``. Where the library is
missing (Google Colab, a fresh hub) it installs it with pip from the repository named in
``pyproject.toml`` (``[project.urls] Repository``); then ``alohamora_lib.viz.notebook.setup()``
turns on what the front end needs (Colab's widget manager). Re-run after changing the URL
or adding a notebook. The README's block between ``<!-- open:start -->`` and
``<!-- open:end -->`` is generated from the same URL.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
NOTEBOOKS = REPO / "notebooks"
README = REPO / "README.md"
TAG = "setup"


def repository() -> str:
    """The repository's public URL, from ``pyproject.toml``."""
    found = re.search(r'^Repository\s*=\s*"([^"]+)"', (REPO / "pyproject.toml").read_text(), re.M)
    if not found:
        raise SystemExit('pyproject.toml needs [project.urls] Repository = "https://github.com/OWNER/NAME"')
    return found.group(1).rstrip("/")


def cell_source(url: str) -> str:
    return (
        "# Setup: install the library where it is missing (Colab, a fresh hub); start the widgets\n"
        "try:\n"
        "    import alohamora_lib\n"
        "except ImportError:\n"
        f'    %pip install -q ipympl "alohamora_lib @ git+{url}"\n'
        "from alohamora_lib.viz.notebook import setup\n"
        "setup()")


def with_setup_cell(nb: dict, url: str) -> dict:
    """``nb`` with its setup cell (inserted before the first code cell, or updated in place)."""
    cell = {"cell_type": "code", "execution_count": None, "metadata": {"tags": [TAG]}, "outputs": [],
            "source": cell_source(url).splitlines(keepends=True)}
    cells = nb["cells"]
    if nb.get("nbformat_minor", 0) >= 5 or any("id" in c for c in cells):  # nbformat 4.5: every cell has an id
        cell = {"id": "setup", **cell}
    tagged = [i for i, c in enumerate(cells) if TAG in c.get("metadata", {}).get("tags", [])]
    if tagged:
        cells[tagged[0]] = cell
        for i in reversed(tagged[1:]):
            del cells[i]
    else:
        first = next((i for i, c in enumerate(cells) if c["cell_type"] == "code"), len(cells))
        cells.insert(first, cell)
    return nb


def render_readme(url: str) -> str:
    slug = re.sub(r"^https://github\.com/", "", url)
    lessons = sorted(p.name for p in NOTEBOOKS.glob("[0-9][0-9]*-*.ipynb"))
    colab = " · ".join(f"[{name.split('-')[0]}](https://colab.research.google.com/github/{slug}/blob/HEAD/notebooks/{name})"
                       for name in lessons)
    block = "\n".join([
        f"- **Binder** (nothing to install; a few minutes to start): "
        f"[the lessons in JupyterLab](https://mybinder.org/v2/gh/{slug}/HEAD"
        "?urlpath=lab/tree/notebooks/00-start-here.ipynb)"
        f" · [the explorer alone, with Voilà](https://mybinder.org/v2/gh/{slug}/HEAD?urlpath=voila/render/notebooks/"
        "explorer-dashboard.ipynb)",
        f"- **Google Colab** (one lesson at a time; its first cell installs the library): {colab}",
    ])
    text = README.read_text()
    pattern = re.compile(r"(<!-- open:start -->\n).*?(<!-- open:end -->)", re.S)
    if not pattern.search(text):
        raise SystemExit("README.md has no <!-- open:start --> ... <!-- open:end --> markers")
    return pattern.sub(lambda m: m.group(1) + block + "\n" + m.group(2), text)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="change nothing; exit 1 if anything is out of date")
    args = parser.parse_args()
    url = repository()
    wanted = {README: render_readme(url)}
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        nb = with_setup_cell(json.loads(path.read_text()), url)
        wanted[path] = json.dumps(nb, indent=1, ensure_ascii=False) + "\n"
    stale = [p for p, text in wanted.items() if p.read_text() != text]
    if args.check:
        print("\n".join(f"out of date (run python tools/setup_cell.py): {p.relative_to(REPO)}" for p in stale)
              or "setup cells and README links up to date")
        return 1 if stale else 0
    for path in stale:
        path.write_text(wanted[path])
    print(f"updated {len(stale)} file(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
