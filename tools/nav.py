"""Generate the lessons' navigation from their file names, and check every relative link.

    python tools/nav.py           # rewrite the nav cells and the README's lesson list
    python tools/nav.py --check   # exit 1 if anything is out of date or a link is dead

Each lesson ``notebooks/NN-kebab-name.ipynb`` (``NNa-...`` sorts between NN and NN+1) has
a markdown cell tagged ``nav`` first and last; their text is generated here: previous, contents (``00-start-here``),
next.
The README's lesson table between ``<!-- lessons:start -->`` and ``<!-- lessons:end -->``
is generated from each lesson's first ``# `` heading and ``docs/img/lesson-NN.png``, with each lesson's
Run All time before and now from ``docs/lesson-times.json`` (``benchmarks/lessons.py --against``).
"""
from __future__ import annotations

import argparse
import html
import json
import re
import sys
from pathlib import Path
from urllib.parse import unquote

REPO = Path(__file__).resolve().parent.parent
NOTEBOOKS = REPO / "notebooks"
README = REPO / "README.md"
NAME = re.compile(r"^(\d\d[a-z]?)-([a-z0-9-]+)\.ipynb$")
#: Notebooks outside the lesson sequence (no number, no nav cells), e.g. the explorer dashboard.
EXTRA = re.compile(r"^[a-z][a-z0-9-]*\.ipynb$")
LINK = re.compile(r"\]\(([^)\s]+)\)|<img [^>]*src=\"([^\"]+)\"")


def lessons() -> list[Path]:
    found = sorted(p for p in NOTEBOOKS.glob("*.ipynb") if NAME.match(p.name))
    bad = [p.name for p in NOTEBOOKS.glob("*.ipynb") if not NAME.match(p.name) and not EXTRA.match(p.name)]
    if bad:
        raise SystemExit(f"notebook names must be NN-kebab-case.ipynb (lessons) or kebab-case.ipynb: {bad}")
    return found


def short_title(path: Path) -> str:
    """``NN · `` and the lesson's heading up to its colon (the file name's words if it has none)."""
    number, words = NAME.match(path.name).groups()
    title = heading(json.loads(path.read_text())).split(":")[0].strip()
    return f"{number} · {title or words.replace('-', ' ').capitalize()}"


def heading(nb: dict) -> str:
    for cell in nb["cells"]:
        if cell["cell_type"] == "markdown":
            for line in "".join(cell["source"]).splitlines():
                if line.startswith("# "):
                    return line[2:].strip()
    raise SystemExit("a lesson has no '# ' heading")


def nav_text(paths: list[Path], i: int) -> str:
    parts = []
    if i > 0:
        parts.append(f"[← {short_title(paths[i - 1])}]({paths[i - 1].name})")
    if i != 0:
        parts.append(f"[Contents]({paths[0].name})")
    if i + 1 < len(paths):
        parts.append(f"[{short_title(paths[i + 1])} →]({paths[i + 1].name})")
    return " | ".join(parts)


def render_nav(paths: list[Path]) -> dict[Path, str]:
    """Each notebook's JSON text with its nav cells regenerated."""
    out = {}
    for i, path in enumerate(paths):
        nb = json.loads(path.read_text())
        navs = [c for c in nb["cells"] if "nav" in c.get("metadata", {}).get("tags", [])]
        if len(navs) != 2 or nb["cells"][0] is not navs[0] or nb["cells"][-1] is not navs[1]:
            raise SystemExit(f"{path.name}: needs a markdown cell tagged 'nav' first and last")
        for cell in navs:
            cell["source"] = nav_text(paths, i)
        out[path] = json.dumps(nb, indent=1, ensure_ascii=False) + "\n"
    return out


def figure_alts() -> dict:
    """Each lesson figure's text alternative, as ``tools/lesson_figures.py`` last wrote them."""
    path = REPO / "docs" / "img" / "lesson-figures.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def lesson_times() -> dict:
    """``benchmarks/lessons.py --against``'s measurement: ``{"before", "now", "load", "seconds": {NN: [s, s]}}``."""
    path = REPO / "docs" / "lesson-times.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def _seconds(times: dict, number: str) -> str:
    pair = times.get("seconds", {}).get(number, [None, None])
    return " → ".join("–" if x is None else f"{x:.1f}" for x in pair)


def render_readme(paths: list[Path]) -> str:
    times = lesson_times()
    head = f"Run All, s ({times['before']} → {times['now']})" if times else ""
    rows = [f"| lesson | what it teaches | {head} | |" if times else "| lesson | what it teaches | |",
            "|---|---|---:|---|" if times else "|---|---|---|"]
    for path in paths:
        nb = json.loads(path.read_text())
        number = NAME.match(path.name).group(1)
        img = REPO / "docs" / "img" / f"lesson-{number}.png"
        rest = heading(nb).partition(":")[2].strip() or heading(nb)
        alt = html.escape(figure_alts().get(number) or f"A figure of lesson {number}: {rest}", quote=True)
        fig = f'<img src="docs/img/{img.name}" alt="{alt}" width="260">' if img.is_file() else ""
        run = f" {_seconds(times, number)} |" if times else ""
        rows.append(f"| [{short_title(path)}](notebooks/{path.name}) | {rest} |{run} {fig} |")
    if times:
        rows += ["", f"Run All: each lesson top to bottom in a fresh kernel on the default data, a lesson of "
                 f"{times['before']} and then the same lesson now, one after the other on a shared "
                 f"{times['cores']}-core machine at a load average of {times['load']} "
                 "(`python benchmarks/lessons.py --against CHECKOUT --repeat "
                 f"{times.get('repeat', 1)} --json docs/lesson-times.json`, "
                 "the faster of the runs); "
                 "– where the lesson did not exist."]
    text = README.read_text()
    pattern = re.compile(r"(<!-- lessons:start -->\n).*?(<!-- lessons:end -->)", re.S)
    if not pattern.search(text):
        raise SystemExit("README.md has no <!-- lessons:start --> ... <!-- lessons:end --> markers")
    return pattern.sub(lambda m: m.group(1) + "\n".join(rows) + "\n" + m.group(2), text)


def dead_links() -> list[str]:
    """Relative links in README.md and in the notebooks' markdown that point at nothing."""
    sources = [(README, README.read_text())]
    for path in NOTEBOOKS.glob("*.ipynb"):
        nb = json.loads(path.read_text())
        sources.append((path, "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")))
    dead = []
    for path, text in sources:
        for match in LINK.finditer(text):
            target = match.group(1) or match.group(2)
            if re.match(r"^[a-z]+:", target) or target.startswith("#"):
                continue
            file = unquote(target.split("#")[0])
            if file and not (path.parent / file).exists():
                dead.append(f"{path.relative_to(REPO)}: {target}")
    return dead


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="change nothing; exit 1 if out of date or a link is dead")
    args = parser.parse_args()
    paths = lessons()
    wanted = render_nav(paths)
    wanted[README] = render_readme(paths)
    stale = [p for p, text in wanted.items() if p.read_text() != text]
    if args.check:
        problems = [f"out of date (run python tools/nav.py): {p.relative_to(REPO)}" for p in stale] + [
            f"dead link: {d}" for d in dead_links()]
        print("\n".join(problems) or "navigation up to date, no dead links")
        return 1 if problems else 0
    for p in stale:
        p.write_text(wanted[p])
    print(f"updated {len(stale)} file(s)")
    dead = dead_links()
    if dead:
        print("dead links:\n" + "\n".join(dead))
    return 1 if dead else 0


if __name__ == "__main__":
    sys.exit(main())
