"""Run untrusted code (a student's notebook) isolated from the grader: bubblewrap when it works.

With `bubblewrap <https://github.com/containers/bubblewrap>`_ (``apt-get install bubblewrap``;
the sandbox of Flatpak), the process starts in an empty file system that shows only what it needs,
read-only: the system's programs and libraries (``/usr``, ``/lib*``, ``/bin``, ``/sbin`` and the few
files of ``/etc`` that programs read), the Python interpreter and its environment, the installed
library and the data folder, wherever these live (``/tmp`` included). Its own work folder, a tmpfs of
:data:`WORK_BYTES` that nothing leaves, is the only writable place; nothing else of the machine (home folders, the
submissions, the course folder, the outputs, another student's files) is there at all. It has no network (a
loopback of its own), its own process table, runs as an unprivileged user and dies with the grader. A control
group (where the grader may make one: as root, cgroup v1 or v2) caps the notebook's processes and its memory as a
whole; without one, a memory limit per process. Without bubblewrap, a grader running as root drops
to the ``nobody`` user (no write access, but other files and processes stay visible); otherwise the
notebook runs with the grader's rights, and :func:`isolation` says so, for the table to warn.
Either way the process gets a clean environment (no tokens of the grader's, no sign of grading).
"""
from __future__ import annotations

import contextlib
import functools
import itertools
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from ..errors import AlohamoraDataError

NOBODY = 65534
#: What the sandboxed process may keep of the grader's environment (nothing secret).
KEEP_ENV = ("PATH", "LANG", "LC_ALL", "OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")
#: One thread per notebook for NumPy's BLAS: the jobs are the parallelism, and BLAS threads spinning beside
#: another job's kernel cost more CPU than they save (a notebook's arrays are small).
ONE_THREAD = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}
#: The system's folders a Python program needs (read-only); those that are links are made the same links.
SYSTEM = ("/usr", "/bin", "/sbin", "/lib", "/lib32", "/lib64", "/libx32")
#: The files of /etc that the interpreter, NumPy and matplotlib read (locale, time zone, libraries, fonts).
ETC = ("/etc/ld.so.cache", "/etc/ld.so.conf", "/etc/ld.so.conf.d", "/etc/localtime", "/etc/fonts",
       "/etc/alternatives", "/etc/nsswitch.conf", "/etc/mime.types")
#: Tasks (processes and threads) and, by default, bytes of memory one notebook may use as a whole.
MAX_TASKS = 256
#: Bytes the notebook may write in its work folder (a tmpfs), and where the grader's files for it are shown.
WORK_BYTES = 512 * 2**20
SEED = "/run/alohamora"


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
    """A clean environment for the sandboxed process: its work folder as home, nothing of the grader's secrets, and
    nothing that says it is graded."""
    env = {k: os.environ[k] for k in KEEP_ENV if k in os.environ}
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "/usr/bin:/bin")
    env.update(ONE_THREAD)
    env.update(HOME=str(workdir), TMPDIR="/tmp", MPLBACKEND="Agg", PYTHONNOUSERSITE="1", USER="student",
               LOGNAME="student", JUPYTER_RUNTIME_DIR=str(workdir / ".runtime"), IPYTHONDIR=str(workdir / ".ipython"),
               MPLCONFIGDIR=str(workdir / ".matplotlib"), JUPYTER_PLATFORM_DIRS="1",
               XDG_CACHE_HOME=str(workdir / ".cache"), XDG_CONFIG_HOME=str(workdir / ".config"))
    env.update(extra or {})
    return env


def _library_folder() -> Path:
    import alohamora_lib

    return Path(alohamora_lib.__file__).resolve().parent


def visible() -> list[Path]:
    """The folders of the interpreter and the library that the sandbox shows, read-only (outermost only)."""
    found = [Path(sys.prefix), Path(sys.base_prefix), Path(sys.exec_prefix),
             Path(sys.executable).resolve().parent.parent,
             _library_folder()]
    # editable installs' finders
    found += [Path(p) for p in sys.path if p and Path(p).is_dir() and "site-packages" in p]
    found = sorted({p.resolve() for p in found if p.exists()}, key=lambda p: len(p.parts))
    kept: list[Path] = []
    for path in found:
        if not any(k == path or k in path.parents for k in kept) and path != Path("/"):
            kept.append(path)
    return kept


def _bind(path: Path, flag: str = "--ro-bind") -> list[str]:
    """bubblewrap's arguments that show ``path`` (a link as the same link, to be followed by what it names)."""
    if path.is_symlink():
        return ["--symlink", os.readlink(path), str(path)]
    return [flag, str(path), str(path)] if path.exists() else []


def command(argv: list[str], workdir: Path, readable=()) -> list[str]:
    """``argv`` wrapped to run isolated with ``workdir`` its only writable folder: a tmpfs of :data:`WORK_BYTES`
    at that path, the grader's files for it read-only at :data:`SEED`.

    Shown read-only: the system, the interpreter, the library and ``readable`` (the data); nothing else.
    """
    bwrap = _bwrap()
    if bwrap is None:
        return list(argv)
    args = [bwrap, "--unshare-all", "--die-with-parent", "--new-session", "--uid", str(NOBODY), "--gid",
            str(NOBODY), "--dev", "/dev", "--proc", "/proc", "--tmpfs", "/tmp", "--dir", "/etc"]
    for name in SYSTEM + ETC:
        args += _bind(Path(name))
    for path in [*visible(), *(Path(p).resolve() for p in readable)]:
        args += _bind(path)
    # the work folder: a tmpfs of WORK_BYTES at the same path (so nothing the notebook writes reaches the
    # machine's disk, and it counts as the notebook's memory), the grader's files for it shown read-only at SEED
    args += ["--ro-bind", str(workdir), SEED, "--size", str(WORK_BYTES), "--tmpfs", str(workdir),
             "--chdir", str(workdir), "--"]
    return args + list(argv)


def seed(workdir: Path) -> str:
    """Where the sandboxed process finds the files the grader put in ``workdir`` (:data:`SEED` in bubblewrap)."""
    return SEED if _bwrap() else str(workdir)


def check_start(workdir: Path) -> None:
    """Start the interpreter in a sandbox once and import what a graded notebook needs; a sandbox that cannot
    stops the grading here, before any notebook, with one line saying what to fix (never a student's 0). Once it
    started, it is not tried again in this process for the same view."""
    view = tuple(visible())
    if view in _STARTED:
        return
    prepare_workdir(workdir)
    probe = [sys.executable, "-I", "-c", "import ipykernel, nbclient, numpy, alohamora_lib"]
    try:
        proc = subprocess.run(command(probe, workdir), capture_output=True, timeout=120, cwd=workdir,
                              env=environment(workdir))
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise AlohamoraDataError(f"the grading sandbox could not start Python ({exc}); nothing was graded") from None
    if proc.returncode != 0:
        said = (proc.stderr.decode(errors="replace").strip().splitlines() or ["no message"])[-1][:300]
        raise AlohamoraDataError(
            f"the grading sandbox cannot start Python or import the library ({said}); nothing was graded. "
            f"It shows {', '.join(map(str, visible()))}: install the library and Jupyter into this interpreter's "
            "environment (pip install 'alohamora_lib[classroom]'), or run without bubblewrap to see the cause")
    _STARTED.add(view)


#: The sandbox views (:func:`visible`) in which Python started in this process.
_STARTED: set = set()


# --- limits ----------------------------------------------------------------------------------------------

_COUNT = itertools.count()


def _cgroup_roots() -> dict | None:
    """Where this process may make control groups for the pids and memory controllers: ``{"v2": path}`` or
    ``{"pids": path, "memory": path}`` (cgroup v1), or None."""
    if not hasattr(os, "geteuid") or os.geteuid() != 0:
        return None
    v2 = Path("/sys/fs/cgroup")
    if (v2 / "cgroup.controllers").is_file():
        if {"pids", "memory"} <= set((v2 / "cgroup.subtree_control").read_text().split()):
            return {"v2": v2}
        return None
    v1 = {c: v2 / c for c in ("pids", "memory")}
    if all((p / "cgroup.procs").is_file() and os.access(p, os.W_OK) for p in v1.values()):
        return v1
    return None


def cgroup_limits() -> bool:
    """Whether each notebook's processes and memory are capped as a whole here (a control group can be made)."""
    return _cgroup_roots() is not None


class Limits:
    """The limits of one notebook's sandbox, as a context: a control group capping its tasks (processes and
    threads: :data:`MAX_TASKS`) and its memory as a whole (``memory`` bytes), emptied and removed at the end; where
    none can be made, a memory limit per process. ``preexec`` is the ``Popen`` hook that puts the child in."""

    def __init__(self, memory_bytes: int | None):
        self.memory, self.groups, self.kind = memory_bytes, [], "per process"

    def __enter__(self):
        roots = _cgroup_roots()
        name = f"alohamora-{os.getpid()}-{next(_COUNT)}"
        try:
            if roots and "v2" in roots:
                group = roots["v2"] / name
                group.mkdir()
                self.groups = [group]
                (group / "pids.max").write_text(str(MAX_TASKS))
                if self.memory:
                    (group / "memory.max").write_text(str(self.memory))
                    with contextlib.suppress(OSError):
                        (group / "memory.swap.max").write_text("0")
            elif roots:
                self.groups = [roots["pids"] / name, roots["memory"] / name]
                for group in self.groups:
                    group.mkdir()
                (self.groups[0] / "pids.max").write_text(str(MAX_TASKS))
                if self.memory:
                    (self.groups[1] / "memory.limit_in_bytes").write_text(str(self.memory))
                    with contextlib.suppress(OSError):
                        (self.groups[1] / "memory.memsw.limit_in_bytes").write_text(str(self.memory))
            self.kind = "cgroup" if self.groups else "per process"
        except OSError:
            self._remove()
            self.kind = "per process"
        return self

    def preexec(self) -> None:
        os.setsid()
        for group in self.groups:
            (group / "cgroup.procs").write_text(str(os.getpid()))
        if self.memory and not self.groups:
            resource.setrlimit(resource.RLIMIT_AS, (self.memory, self.memory))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        resource.setrlimit(resource.RLIMIT_FSIZE, (2**30, 2**30))
        if _bwrap() is None and isolation() == "nobody":
            os.setgroups([])
            os.setgid(NOBODY)
            os.setuid(NOBODY)

    def explain(self, reason: str) -> str:
        """``reason`` with the limit that ended the notebook said, where the control group counted it."""
        for group in self.groups:
            for name, what in (("memory.events", "oom_kill"), ("memory.oom_control", "oom_kill"),
                               ("pids.events", "max")):
                with contextlib.suppress(OSError, ValueError):
                    counts = dict(line.split()[:2] for line in (group / name).read_text().splitlines() if " " in line)
                    if int(counts.get(what, 0)) > 0 and reason:
                        limit = (f"its memory limit ({self.memory / 2**30:g} GB for the notebook as a whole)"
                                 if what == "oom_kill" else f"its limit of {MAX_TASKS} processes and threads")
                        return f"{reason} — the notebook reached {limit}"
        return reason

    def _remove(self) -> None:
        for group in self.groups:
            for _ in range(50):
                try:
                    pids = [int(p) for p in (group / "cgroup.procs").read_text().split()]
                except OSError:
                    break
                for pid in pids:
                    with contextlib.suppress(OSError):
                        os.kill(pid, signal.SIGKILL)
                try:
                    group.rmdir()
                    break
                except OSError:
                    time.sleep(0.05)
        self.groups = []

    def __exit__(self, *exc):
        self._remove()
        return False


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
