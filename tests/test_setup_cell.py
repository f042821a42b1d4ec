"""Each notebook's setup cell (Colab, a fresh hub) and what it calls."""
import subprocess
import sys
import types

from paths import REPO


def test_every_notebook_starts_with_the_setup_cell_and_the_readme_links_are_current():
    proc = subprocess.run([sys.executable, str(REPO / "tools" / "setup_cell.py"), "--check"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_the_setup_cell_installs_only_when_the_library_is_missing():
    sys.path.insert(0, str(REPO / "tools"))
    try:
        import setup_cell
    finally:
        sys.path.pop(0)
    source = setup_cell.cell_source("https://example.org/repo")
    lines = source.splitlines()
    assert lines[1:4] == ["try:", "    import alohamora_lib", "except ImportError:"]
    assert lines[4].strip() == '%pip install -q ipympl "alohamora_lib @ git+https://example.org/repo"'
    nb = {"cells": [{"cell_type": "markdown", "metadata": {}, "source": "# t"},
                    {"cell_type": "code", "metadata": {}, "source": "x = 1", "outputs": [], "execution_count": None}]}
    once = setup_cell.with_setup_cell(nb, "https://example.org/repo")
    assert [c["cell_type"] for c in once["cells"]] == ["markdown", "code", "code"]
    twice = setup_cell.with_setup_cell(once, "https://example.org/other")
    assert len(twice["cells"]) == 3 and "other" in "".join(twice["cells"][1]["source"])
    assert "id" not in twice["cells"][1]
    with_ids = {"nbformat_minor": 5, "cells": [dict(c, id=f"c{i}") for i, c in enumerate(nb["cells"][:1])]}
    assert setup_cell.with_setup_cell(with_ids, "https://example.org/repo")["cells"][-1]["id"] == "setup"


def test_setup_turns_on_colabs_widget_manager_only_on_colab(monkeypatch):
    from alohamora_lib.viz import notebook
    calls = []
    output = types.SimpleNamespace(enable_custom_widget_manager=lambda: calls.append("on"))
    notebook.setup()
    assert not notebook.on_colab() and calls == []
    colab = types.ModuleType("google.colab")
    colab.output = output
    monkeypatch.setitem(sys.modules, "google", types.ModuleType("google"))
    monkeypatch.setitem(sys.modules, "google.colab", colab)
    monkeypatch.setattr(sys.modules["google"], "colab", colab, raising=False)
    assert notebook.on_colab()
    notebook.setup()
    assert calls == ["on"]


def test_without_a_repository_the_setup_cell_installs_nothing_and_does_not_fail(monkeypatch, capsys):
    sys.path.insert(0, str(REPO / "tools"))
    try:
        import setup_cell
    finally:
        sys.path.pop(0)
    source = setup_cell.cell_source(None)
    assert "pip" not in source and "http" not in source
    monkeypatch.setitem(sys.modules, "alohamora_lib.viz.notebook", None)   # the library is missing
    exec(source, {})
    assert "alohamora_lib is not installed here" in capsys.readouterr().out
