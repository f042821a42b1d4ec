"""Insert or update the setup cell of every notebook, and the README's links to Binder and Colab.

    python tools/setup_cell.py           # write them
    python tools/setup_cell.py --check   # exit 1 if a notebook or the README is out of date

The setup cell is each notebook's first code cell, tagged ``setup``. When ``pyproject.toml``
names the project's public repository (``[project.urls] Repository``), the cell installs the
library with pip from it where the library is missing (Google Colab, a fresh hub), and the
README's block between ``<!-- open:start -->`` and ``<!-- open:end -->`` links to Binder and
Colab at that address. Without it, the cell installs nothing (it says the library is missing)
and the README block says how to turn the links on. Either way the cell then calls
``alohamora_lib.viz.notebook.setup()`` (Colab's widget manager). Re-run after setting the URL
or adding a notebook.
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


def repository() -> str | None:
    """The repository's public URL, from ``pyproject.toml`` (``[project.urls] Repository``), or None."""
    found = re.search(r'^Repository\s*=\s*"([^"]+)"', (REPO / "pyproject.toml").read_text(), re.M)
    return found.group(1).rstrip("/") if found else None


def cell_source(url: str | None) -> str:
    if url is None:
        return (
            "# Setup: start the widgets (the README's quick start installs the library)\n"
            "try:\n"
            "    from alohamora_lib.viz.notebook import setup\n"
            "except ImportError:\n"
            '    print("alohamora_lib is not installed here: see the quick start in the README")\n'
            "else:\n"
            "    setup()")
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


NO_LINKS = (
    "- **Binder and Google Colab**: no links yet — they need the project's public repository. A course that\n"
    "  publishes its copy on GitHub sets its address in `pyproject.toml` (`[project.urls] Repository =\n"
    '  "https://github.com/OWNER/NAME"`) and runs `python tools/setup_cell.py`: this list then links\n'
    "  every lesson to Binder and Colab, and each notebook's first cell installs the library from that\n"
    "  address where it is missing (until then that cell installs nothing).")


def render_readme(url: str | None) -> str:
    text = README.read_text()
    pattern = re.compile(r"(<!-- open:start -->\n).*?(<!-- open:end -->)", re.S)
    if not pattern.search(text):
        raise SystemExit("README.md has no <!-- open:start --> ... <!-- open:end --> markers")
    if url is None:
        return pattern.sub(lambda m: m.group(1) + NO_LINKS + "\n" + m.group(2), text)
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
