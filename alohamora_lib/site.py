"""The ``site`` command: the lessons, executed, as a static HTML site (Sphinx, myst-nb, the book theme).

    python -m alohamora_lib site --out DIR [--data ROOT] [--jobs N]

Each lesson runs once (myst-nb's execution), on the data folder given (the default data
unless told), and its outputs become the page: every figure an ``<img>`` with its text alternative, the explorer
its static figure and readout (widgets need a kernel); the executed notebooks are published
in ``notebooks/`` beside the pages. Nothing is fetched from the network,
at build time or when a page is read: MathJax and the theme's assets are copied into the
site, so an instructor can publish the folder on any static host or link it from an LMS.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from .shipped import NOTEBOOKS
from .errors import AlohamoraDataError

MARKER = ".alohamora-site"

CONF = '''\
project = "Alohamora"
author = "the Alohamora authors"
extensions = ["myst_nb", "sphinx-mathjax-offline"]  # MathJax from the site itself, not a CDN
myst_enable_extensions = ["dollarmath", "amsmath"]
html_theme = "sphinx_book_theme"
html_title = "Alohamora: IMU attitude estimation"
html_theme_options = {"show_toc_level": 2}
html_show_sourcelink = False
html_last_updated_fmt = None
language = "en"
exclude_patterns = ["_build", "**.ipynb_checkpoints"]
# every lesson run once, on the data the command was given; a lesson that fails stops the build
# (`python benchmarks/site.py` times it with 1 and 2 jobs)
nb_execution_mode = "force"
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True
# widgets need a kernel: a page shows the static figure each widget also carries (text/html)
nb_mime_priority_overrides = [("html", "application/vnd.jupyter.widget-view+json", None)]
nb_ipywidgets_js = {}
# nbclient (myst-nb runs the lessons with it) plays no Output widget: its stand-in answers the kernel on the
# socket where it waits for the cell's reply, which is then now and then not seen until the time limit
# (nbclient issue 312; lesson 05's interact hit it). A widget cell's output (the toy's figure) lands in the cell.
import nbclient.client
nbclient.client.NotebookClient.on_comm_open_jupyter_widget = lambda self, msg: None
'''

INDEX = """\
# Alohamora: IMU attitude estimation

Estimate the 3-D attitude of a real IMU three ways (gyro integration, accelerometer tilt
and a complementary filter) and check every step against Vicon motion capture.

This is the static edition of the lessons: each was run once, on {data}, and is shown
with its outputs. Every figure has a text alternative; the interactive explorer of lesson
05 is shown as one of its figures, with its numbers. To change the code and move the
sliders, open the notebooks in JupyterLab; each lesson, run, with its outputs, is also in
this site's `notebooks/` folder.

```{{toctree}}
:maxdepth: 1
:caption: Lessons

{lessons}
```
"""


def lessons(folder: Path = NOTEBOOKS) -> list[Path]:
    """The lesson notebooks, in order (``00-...`` to ``08-...``)."""
    return sorted(folder.glob("[0-9][0-9]*-*.ipynb"))


def _source(src: Path, data_label: str) -> None:
    """The Sphinx source folder: the lessons (setup cells hidden), ``conf.py`` and ``index.md``."""
    names = []
    for nb_path in lessons():
        nb = json.loads(nb_path.read_text(encoding="utf-8"))
        for cell in nb["cells"]:
            tags = cell.get("metadata", {}).get("tags", [])
            if "setup" in tags:  # the front end's set-up (Colab's widget manager): nothing to read
                cell["metadata"]["tags"] = [*tags, "remove-cell"]
        (src / nb_path.name).write_text(json.dumps(nb, indent=1, ensure_ascii=False), encoding="utf-8")
        names.append(nb_path.stem)
    (src / "conf.py").write_text(CONF, encoding="utf-8")
    (src / "index.md").write_text(INDEX.format(data=data_label, lessons="\n".join(names)), encoding="utf-8")


def build_site(out, data=None, jobs: int = 1, quiet: bool = True) -> Path:
    """Build the static site into ``out`` (created, or a folder an earlier build made); returns ``out``.

    The lessons' kernels see ``ALOHAMORA_DATA`` = ``data`` (default: the generated default
    data). ``jobs`` lessons run at a time. Raises AlohamoraDataError if a lesson fails.
    """
    from .data import DEFAULT_ROOT, resolve_root

    out = Path(out)
    if out.exists() and any(out.iterdir()) and not (out / MARKER).exists():
        raise AlohamoraDataError(f"{out}: not empty and not made by 'site'; choose a new folder")
    root = resolve_root(data, report=False).path if data is not None else DEFAULT_ROOT
    label = "the generated default data" if Path(root).resolve() == Path(DEFAULT_ROOT).resolve() else "the course data"
    env = dict(os.environ, ALOHAMORA_DATA=str(root), MPLBACKEND="module://matplotlib_inline.backend_inline")
    with tempfile.TemporaryDirectory(prefix="alohamora-site-") as tmp:
        src, build = Path(tmp) / "src", Path(tmp) / "html"
        src.mkdir()
        _source(src, label)
        cmd = [sys.executable, "-m", "sphinx", "-b", "html", "-j", str(jobs), "-d", str(Path(tmp) / "doctrees"),
               *(["-q"] if quiet else []), str(src), str(build)]
        proc = subprocess.run(cmd, env=env, cwd=tmp, capture_output=True, text=True)
        if proc.returncode != 0:
            tail = (proc.stderr or proc.stdout).strip().splitlines()[-12:]
            raise AlohamoraDataError("the site could not be built:\n" + "\n".join(tail))
        shutil.rmtree(build / ".doctrees", ignore_errors=True)
        executed = Path(tmp) / "jupyter_execute"  # myst-nb's executed notebooks: published beside the pages
        if executed.is_dir():
            (build / "notebooks").mkdir()
            for nb_path in executed.glob("*.ipynb"):
                shutil.copy2(nb_path, build / "notebooks" / nb_path.name)
        if out.exists():
            shutil.rmtree(out)
        shutil.copytree(build, out)
    (out / MARKER).write_text("made by python -m alohamora_lib site\n")
    return out
