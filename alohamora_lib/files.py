"""Writing output files safely: checked before computing, written beside then renamed, claimed once.

* :func:`check_output_file` and :func:`check_output_folder` say what is wrong with an output
  path before any work is done (a parent that is a file, a read-only folder, a folder where a
  file is asked for);
* :func:`write_atomic` writes into a temporary file beside the target and renames it into
  place, so that a run killed mid-write leaves no truncated file; with ``exclusive`` it claims
  the final name with a hard link, which fails if another run created it meanwhile;
* :class:`FolderLock` keeps two runs from writing into one folder at once;
* :func:`claimed_folder` makes (or reuses) a command's output folder under that lock, refusing
  a non-empty folder the command did not make.
"""
from __future__ import annotations

import contextlib
import errno
import os
import tempfile
import warnings
from pathlib import Path

from .errors import AlohamoraDataError


def _nearest_existing(path: Path) -> Path:
    """``path`` or its nearest ancestor that exists (``path`` made absolute)."""
    path = Path(os.path.abspath(path))
    while not path.exists() and not path.is_symlink() and path != path.parent:
        path = path.parent
    return path


def _check_parent(out: Path, holder: Path) -> None:
    """``holder``, the folder that will hold ``out``, must be (or become) a writable folder."""
    from .data import _link_problem

    existing = _nearest_existing(holder)
    if _link_problem(existing):
        raise AlohamoraDataError(f"{out}: cannot write there: {existing} {_link_problem(existing)}")
    if not existing.is_dir():
        raise AlohamoraDataError(f"{out}: cannot write there: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise AlohamoraDataError(f"{out}: cannot write there: the folder {existing} is read-only for this user")


def check_output_file(out: Path, force: bool, suffix: str) -> None:
    """Refuse, before computing, an output file that cannot be written (or must not be overwritten)."""
    if out.suffix != suffix:
        raise AlohamoraDataError(f"{out}: the output must be a {suffix} file")
    if out.is_dir():
        raise AlohamoraDataError(f"{out}: is a folder; the output is one {suffix} file: give a file name "
                                 f"(e.g. {out / ('set1' + suffix)})")
    if not out.parent.is_dir():
        if out.parent.exists():
            raise AlohamoraDataError(f"{out}: cannot write there: {out.parent} is a file, not a folder")
        raise AlohamoraDataError(f"{out}: folder {out.parent} does not exist")
    if out.exists() and not force:
        raise AlohamoraDataError(f"{out}: exists; pass --force to overwrite it")
    _check_parent(out, out.parent)


def check_output_folder(out: Path) -> None:
    """Refuse, before computing, an output folder that cannot be made or written."""
    if out.exists() and not out.is_dir():
        raise AlohamoraDataError(f"{out}: exists and is not a folder")
    _check_parent(out, out)


def write_atomic(path: Path, write, exclusive: bool = False, binary: bool = True) -> Path:
    """Write ``path`` through ``write(file object)`` into a temporary file beside it, then rename.

    With ``exclusive``, the final name is claimed with a hard link: if another run created
    ``path`` meanwhile, nothing is overwritten and the library's error says so.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    try:
        with os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"encoding": "utf-8"})) as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes it private; the output gets the usual mode
        if exclusive:
            try:
                os.link(tmp, path)
            except FileExistsError:
                raise AlohamoraDataError(f"{path}: was created by another run while this one computed; nothing "
                                         "was overwritten (pass --force to overwrite it)") from None
            except OSError as exc:
                if exc.errno not in (errno.EPERM, errno.ENOTSUP, errno.EXDEV, errno.EMLINK):
                    raise
                _claim_without_links(path)
                os.replace(tmp, path)
        else:
            os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _claim_without_links(path: Path) -> None:
    """Where hard links are not supported: claim ``path`` by creating it exclusively (then replaced)."""
    try:
        os.close(os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except FileExistsError:
        raise AlohamoraDataError(f"{path}: was created by another run while this one computed; nothing "
                                 "was overwritten (pass --force to overwrite it)") from None


def write_text(path: Path, text: str) -> Path:
    """``path`` holds ``text`` (UTF-8) once complete, never a part of it."""
    return write_atomic(path, lambda fh: fh.write(text), binary=False)


class FolderLock:
    """A lock file in ``folder``: a second run writing into the folder is refused while the first runs.

    The lock holds the owner's process id; a lock left by a run that no longer exists is taken over.
    """

    NAME = ".alohamora.lock"

    def __init__(self, folder: Path):
        self.path = Path(folder) / self.NAME

    def __enter__(self):
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                owner = self._owner()
                if owner is None and self._age() < 10.0:
                    owner = "starting"  # created this instant; its process id is being written
                if owner == "starting" or (owner is not None and _alive(owner)):
                    raise AlohamoraDataError(
                        f"{self.path.parent}: another run (process {owner}) is writing into this folder; wait "
                        f"for it to finish, or choose another folder") from None
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(self.path)  # left behind by a run that was killed
                continue
            with os.fdopen(fd, "w") as fh:
                fh.write(str(os.getpid()))
            return self
        raise AlohamoraDataError(f"{self.path}: cannot take the folder's lock; remove the file if no run is active")

    def _age(self) -> float:
        import time
        try:
            return time.time() - self.path.stat().st_mtime
        except OSError:
            return 0.0

    def _owner(self) -> int | None:
        try:
            return int(self.path.read_text().strip() or 0) or None
        except (OSError, ValueError):
            return None

    def __exit__(self, *exc):
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path)


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextlib.contextmanager
def claimed_folder(out: Path, marker: str, command: str, force: bool = False):
    """Make (or reuse) ``out`` for ``command`` and hold its lock while the block writes into it.

    The folder is checked under the lock: a second run at once is told another run holds it,
    never that the first run's half-written files are someone else's. A non-empty folder
    without ``marker`` (the file that says ``command`` made it) is refused unless ``force``.
    """
    out = Path(out)
    check_output_folder(out)
    out.mkdir(parents=True, exist_ok=True)
    with FolderLock(out):
        if not force and not (out / marker).is_file():
            if any(p.name != FolderLock.NAME for p in out.iterdir()):
                raise AlohamoraDataError(f"{out}: not empty and not made by '{command}'; choose another folder "
                                         "or pass --force")
        _remove_leftovers(out)
        write_text(out / marker, f"Written by 'python -m alohamora_lib {command}'; safe to overwrite.\n")
        yield out


def _remove_leftovers(out: Path) -> None:
    """Remove, loudly, the half-written files (``.NAME.XXXX.part``) that a killed run left in ``out``.

    Called under the folder's lock: no other run is writing there, so every such file is a leftover.
    """
    leftovers = sorted(p for p in out.rglob(".*.part") if p.is_file())
    for path in leftovers:
        path.unlink()
    if leftovers:
        shown = ", ".join(str(p.relative_to(out)) for p in leftovers[:3]) + (", ..." if len(leftovers) > 3 else "")
        warnings.warn(f"{out}: removed {len(leftovers)} half-written file(s) left by a run that was killed: {shown}",
                      stacklevel=3)
