"""Run untrusted code (a student's notebook) isolated from the grader: bubblewrap when it works.

With `bubblewrap <https://github.com/containers/bubblewrap>`_ (``apt-get install bubblewrap``;
the sandbox of Flatpak), the process sees the file system read-only, its own work folder as the
only writable place, an empty ``/tmp``, no network (a loopback of its own), its own process
table (the grader's processes, command lines and ``/proc`` entries are not there), runs as an
unprivileged user, and dies with the grader. The grader's own folders (its temporary files, the
submissions, the course folder, the outputs) are hidden behind empty folders. Without
bubblewrap, a grader running as root drops to the ``nobody`` user (no write access, but other
files and processes stay visible); otherwise the notebook runs with the grader's rights, and
:func:`isolation` says so, for the table to warn. Either way the process gets a memory limit and
a clean environment (no tokens of the grader's).
"""
from __future__ import annotations

import functools
import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

from ..constants import GRADING_ENV

NOBODY = 65534
#: What the sandboxed process may keep of the grader's environment (nothing secret).
KEEP_ENV = ("PATH", "LANG", "LC_ALL", "OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")
#: One thread per notebook for NumPy's BLAS: the jobs are the parallelism, and BLAS threads spinning beside
#: another job's kernel cost more CPU than they save (a notebook's arrays are small).
ONE_THREAD = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}


@functools.lru_cache(maxsize=1)
def _bwrap() -> str | None:
    """bubblewrap's path if it runs here (user namespaces may be forbidden), else None."""
    path = shutil.which("bwrap")
    if path is None:
        return None
    try:
        proc = subprocess.run([path, "--ro-bind", "/", "/", "--unshare-all", "--uid", str(NOBODY), "--", "true"],
                              capture_output=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return path if proc.returncode == 0 else None


def isolation() -> str:
    """How untrusted code runs here: ``"bubblewrap"``, ``"nobody"`` (root, no bubblewrap) or ``"none"``."""
    if _bwrap():
        return "bubblewrap"
    return "nobody" if hasattr(os, "geteuid") and os.geteuid() == 0 else "none"


def environment(workdir: Path, extra: dict | None = None) -> dict:
    """A clean environment for the sandboxed process: its work folder as home, nothing of the grader's secrets."""
    env = {k: os.environ[k] for k in KEEP_ENV if k in os.environ}
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "/usr/bin:/bin")
    env.update(ONE_THREAD)
    env[GRADING_ENV] = "1"  # the lessons' checks are the grader's here: checks.yours_or_library says so
    env.update(HOME=str(workdir), TMPDIR="/tmp", MPLBACKEND="Agg", PYTHONNOUSERSITE="1",
               JUPYTER_RUNTIME_DIR=str(workdir / ".runtime"), IPYTHONDIR=str(workdir / ".ipython"),
               MPLCONFIGDIR=str(workdir / ".matplotlib"), JUPYTER_PLATFORM_DIRS="1",
               XDG_CACHE_HOME=str(workdir / ".cache"), XDG_CONFIG_HOME=str(workdir / ".config"))
    env.update(extra or {})
    return env


def _needed(path: Path) -> bool:
    """Whether hiding ``path`` would hide the interpreter, the installed library or its data."""
    import alohamora_lib

    keep = [Path(sys.prefix), Path(sys.base_prefix), Path(alohamora_lib.__file__).resolve().parent.parent]
    path = path.resolve()
    return any(k.resolve() == path or path in k.resolve().parents for k in keep)


def command(argv: list[str], workdir: Path, hide=(), readable=()) -> list[str]:
    """``argv`` wrapped to run isolated with ``workdir`` its only writable folder.

    ``hide``: folders (made to look empty) and files (made to look empty) the process must not see;
    ``readable``: folders to show read-only even inside a hidden one (the data).
    """
    bwrap = _bwrap()
    if bwrap is None:
        return list(argv)
    args = [bwrap, "--ro-bind", "/", "/", "--dev", "/dev", "--proc", "/proc", "--tmpfs", "/tmp",
            "--unshare-all", "--die-with-parent", "--new-session", "--uid", str(NOBODY), "--gid", str(NOBODY)]
    for path in hide:
        path = Path(path).resolve()
        if not path.exists() or _needed(path):
            continue
        args += ["--tmpfs", str(path)] if path.is_dir() else ["--ro-bind", "/dev/null", str(path)]
    for path in readable:
        path = Path(path).resolve()
        if path.is_dir():
            args += ["--ro-bind", str(path), str(path)]
    args += ["--bind", str(workdir), str(workdir), "--chdir", str(workdir), "--"]
    return args + list(argv)


def limits(memory_bytes: int | None):
    """A ``preexec_fn`` that sets the memory and file-size limits (and drops to ``nobody`` without bubblewrap)."""
    drop = _bwrap() is None and isolation() == "nobody"

    def apply() -> None:
        os.setsid()
        if memory_bytes:
            resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        resource.setrlimit(resource.RLIMIT_FSIZE, (2**30, 2**30))
        if drop:
            os.setgroups([])
            os.setgid(NOBODY)
            os.setuid(NOBODY)
    return apply


def prepare_workdir(workdir: Path) -> None:
    """Make ``workdir`` writable by the sandboxed user (bubblewrap maps it onto the grader's own user), with a
    copy of matplotlib's font list, which a fresh home would otherwise rebuild for seconds per notebook."""
    workdir.mkdir(parents=True, exist_ok=True)
    try:
        import matplotlib

        fonts = (workdir / ".matplotlib")
        fonts.mkdir(exist_ok=True)
        for cache in Path(matplotlib.get_cachedir()).glob("fontlist-*.json"):
            shutil.copyfile(cache, fonts / cache.name)
    except (ImportError, OSError):
        pass
    if _bwrap() is None and isolation() == "nobody":
        os.chown(workdir, NOBODY, NOBODY)
