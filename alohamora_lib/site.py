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
import re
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
    (src / "conf.py").write_text(CONF + FAILURE_HOOK, encoding="utf-8")
    (src / "index.md").write_text(INDEX.format(data=data_label, lessons="\n".join(names)), encoding="utf-8")


#: What ``conf.py`` adds so that a lesson that fails is named: myst-nb's executor wrapped, its first failure
#: (the lesson, the cell, the lesson's own error) written as JSON to ``$ALOHAMORA_SITE_FAILURE``.
FAILURE_HOOK = '''
import json as _json, os as _os, sys as _sys
import myst_nb.core.execute.direct as _direct
_run = _direct.single_nb_execution


def _named_failure(nb, *args, **kwargs):
    client = _sys._getframe(1).f_locals.get("self")  # myst-nb's client, which knows the lesson's file
    result = _run(nb, *args, **kwargs)
    if result.err is not None and not _os.path.exists(_os.environ["ALOHAMORA_SITE_FAILURE"]):
        code = [c for c in nb.cells if c.cell_type == "code"]
        failed = next((i for i, c in enumerate(code) for o in c.get("outputs", []) if o.get("output_type") == "error"),
                      None)
        err = result.err
        what = (f"{getattr(err, 'ename', '')}: {getattr(err, 'evalue', '')}" if getattr(err, "ename", None)
                else f"{type(err).__name__}: {err}")
        with open(_os.environ["ALOHAMORA_SITE_FAILURE"], "w", encoding="utf-8") as fh:
            _json.dump({"lesson": _os.path.basename(str(getattr(client, "path", ""))),
                        "cell": None if failed is None else failed + 1,
                        "source": "" if failed is None else code[failed].source, "error": what}, fh)
    return result


_direct.single_nb_execution = _named_failure
'''

#: The most characters of a lesson's error or cell shown when the site cannot be built.
SHOWN = 300


def build_site(out, data=None, jobs: int = 1, quiet: bool = True) -> Path:
    """Build the static site into ``out`` (created, or a folder an earlier build made); returns ``out``.

    The lessons' kernels see ``ALOHAMORA_DATA`` = ``data`` (default: the generated default
    data), which must be a data folder in the course's layout with its sets (as ``estimate``
    checks it). ``jobs`` (>= 1) lessons run at a time. ``out`` is held under its lock
    (:func:`~alohamora_lib.files.claimed_folder`) while the lessons run; the pages are built
    beside it and moved in once complete. Raises AlohamoraDataError if a lesson fails, naming the
    lesson, its cell and its error.
    """
    from .data import DEFAULT_ROOT, find_datasets, resolve_root
    from .errors import clipped
    from .files import claimed_folder, move_in, staging_folder

    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise AlohamoraDataError(f"jobs (--jobs) must be a whole number of lessons, at least 1, got {clipped(jobs)}")
    out = Path(out)
    if data is not None:
        root = resolve_root(data, report=False).path
        find_datasets(root)  # estimate's check: a folder in the course's layout, holding sets
    else:
        root = DEFAULT_ROOT
    label = ("the generated default data" if Path(root).resolve() == Path(DEFAULT_ROOT).resolve()
             else f"the data of the folder `{Path(root).resolve().name}`")
    with claimed_folder(out, MARKER, "site") as out, tempfile.TemporaryDirectory(prefix="alohamora-site-") as tmp:
        src, build, failure = Path(tmp) / "src", Path(tmp) / "html", Path(tmp) / "failure.json"
        src.mkdir()
        _source(src, label)
        env = dict(os.environ, ALOHAMORA_DATA=str(root), MPLBACKEND="module://matplotlib_inline.backend_inline",
                   ALOHAMORA_SITE_FAILURE=str(failure), TMPDIR=tmp)  # Sphinx's crash log too stays in tmp
        cmd = [sys.executable, "-m", "sphinx", "-b", "html", "-j", str(jobs), "-d", str(Path(tmp) / "doctrees"),
               *(["-q"] if quiet else []), str(src), str(build)]
        proc = subprocess.run(cmd, env=env, cwd=tmp, capture_output=True, text=True)
        if proc.returncode != 0:
            raise AlohamoraDataError(_failure_text(failure, proc.stderr or proc.stdout))
        shutil.rmtree(build / ".doctrees", ignore_errors=True)
        executed = Path(tmp) / "jupyter_execute"  # myst-nb's executed notebooks: published beside the pages
        if executed.is_dir():
            (build / "notebooks").mkdir()
            for nb_path in executed.glob("*.ipynb"):
                shutil.copy2(nb_path, build / "notebooks" / nb_path.name)
        staging = staging_folder(out)
        try:
            shutil.copytree(build, staging, dirs_exist_ok=True)
            (staging / MARKER).write_text("made by python -m alohamora_lib site\n")
        except OSError as exc:  # a full disk: the old site stays as it was
            shutil.rmtree(staging, ignore_errors=True)
            raise AlohamoraDataError(f"{out}: cannot write the site ({exc.strerror or exc}); the folder was left "
                                     "as it was") from None
        move_in(staging, out)
    return out


def _failure_text(failure: Path, output: str) -> str:
    """The site's build failure in one line: the lesson, its cell and its own error (Sphinx's crash text left out)."""
    from .errors import clipped

    lesson = next(iter(re.findall(r"(\d\d-[\w-]+)\.ipynb", output)), None)
    where = f"lesson {lesson}" if lesson else "a lesson"
    if failure.is_file():
        found = json.loads(failure.read_text(encoding="utf-8"))
        if found.get("lesson", "").endswith(".ipynb"):  # the hook saw which lesson: two may run at once
            where = f"lesson {found['lesson'].removesuffix('.ipynb')}"
        first = next((line for line in found["source"].splitlines() if line.strip()), "")
        cell = f", cell {found['cell']} ({clipped(first, 80)})" if found["cell"] else ""
        return f"the site could not be built: {where} failed{cell}: {clipped(found['error'], SHOWN)}"
    lines = [line.strip() for line in output.splitlines() if line.strip()]
    useful = [line for line in lines if not re.search(r"sphinx-doc|Sphinx error|has been saved|report.*issue|"
                                                      r"^Traceback|^File |^\^", line)]
    return f"the site could not be built: {clipped(useful[-1] if useful else 'Sphinx gave no reason', SHOWN)}"
