"""The README's statements about the files, read against the files: its length, the extras each setup
installs, the module table, and every relative link of the README and the guides in docs/."""
import re
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
README = (REPO / "README.md").read_text()
PACKAGE = REPO / "alohamora_lib"
MAX_LINES = 300


def extras_installed(requirements: Path) -> set[str]:
    """The extras of ``-e .[a,b]`` in a requirements file."""
    found = re.findall(r"^-e \.\[([^\]]*)\]", requirements.read_text(), re.M)
    assert len(found) == 1, f"{requirements.name}: expected one '-e .[...]' line"
    return {name.strip() for name in found[0].split(",")}


def module_table() -> str:
    start = README.index("| module | job |")
    return README[start:README.index("\n\n", start)]


def package_modules() -> set[str]:
    """Every module of the package as the table names it: top-level ``x``, and ``x`` of ``pkg/x.py``."""
    names = set()
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE)
        if path.stem in {"__init__", "__main__"}:
            if len(rel.parts) > 1:
                names.add(rel.parts[-2])
            continue
        names.add(path.stem)
    return names


def test_the_readme_is_short():
    assert len(README.splitlines()) <= MAX_LINES, f"README.md: {len(README.splitlines())} lines (at most {MAX_LINES})"


def test_the_setups_install_what_the_readme_says():
    extras = set(tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["optional-dependencies"])
    assert extras_installed(REPO / "requirements-student.txt") == {"lessons"}
    assert "`requirements-student.txt` is `-e .[lessons]`" in README
    assert extras_installed(REPO / "requirements.txt") == extras, "requirements.txt: not every extra"
    quick_start = README[README.index("## Quick start"):README.index("## Where to open them")]
    for extra in extras - {"lessons"}:
        assert f"`{extra}`" in quick_start, f"the quick start does not say the full setup adds `{extra}`"


def test_the_module_table_names_every_module_and_only_modules():
    table = module_table()
    named = set(re.findall(r"`([a-z_0-9]+)`", table))
    missing = package_modules() - named
    assert not missing, f"README.md's module table leaves out {sorted(missing)}"
    first_column = {name for row in table.splitlines()[2:] for name in re.findall(r"`([a-z_0-9]+)`", row.split("|")[1])}
    unknown = first_column - package_modules()
    assert not unknown, f"README.md's module table names modules that do not exist: {sorted(unknown)}"


@pytest.mark.parametrize("document", ["README.md", *sorted(p.name for p in (REPO / "docs").glob("*.md"))])
def test_every_relative_link_opens(document):
    path = REPO / document if document == "README.md" else REPO / "docs" / document
    text = path.read_text()
    links = re.findall(r"\]\(([^)\s]+)\)", text) + re.findall(r'src="([^"]+)"', text)
    for link in links:
        if re.match(r"[a-z]+:", link) or link.startswith("#"):
            continue
        target = (path.parent / link.split("#")[0]).resolve()
        assert target.exists(), f"{document}: the link {link} points at nothing"
