"""Reading inputs and writing outputs safely: inputs checked before opening, outputs beside then renamed.

* :func:`open_input` opens a file to read only if it is a regular file (never a named pipe, a
  device or a link to one, which would hang or read without end) within a size limit a user
  can raise (:func:`max_input_bytes`); :func:`read_input_text` decodes it (UTF-8, UTF-16 with
  its BOM, else Windows-1252, said so; a binary file is refused);
* :func:`open_zip` and :func:`read_member` read an archive with limits on each member's
  uncompressed size and on its compression ratio, checked from the headers before inflating;
  a corrupt archive is the library's error naming the file and the member;
* :func:`validate_output_place` refuses an output inside a data folder or onto an input
  (resolved paths, links followed), whatever ``--force`` says;
* :func:`validate_output_file` and :func:`validate_output_folder` say what is wrong with an output
  path before any work is done (a parent that is a file, a read-only folder, a folder where a
  file is asked for);
* :func:`write_atomic` writes into a temporary file beside the target and renames it into
  place, so that a run killed mid-write (or a full disk) leaves no truncated file, and removes
  the hidden half-written files a killed run left beside it (:func:`remove_stale_parts`); with
  ``exclusive`` it claims the final name with a hard link, which fails if another run created
  it meanwhile;
* :class:`FolderLock` keeps two runs from writing into one folder at once;
* :func:`claimed_folder` is the one output guard of every command that writes a folder
  (``report``, ``synthesize``, ``site``, ``assignments build``, the feedback pages): it makes (or
  reuses) the folder under that lock, refusing a non-empty folder the command did not make;
  :func:`staging_folder` and :func:`move_in` fill a hidden folder beside it and move the result in.
"""
from __future__ import annotations

import contextlib
import errno
import os
import re
import stat
import tempfile
import warnings
import zipfile
from pathlib import Path

from .constants import SYNTHETIC_MARKER
from .errors import AlohamoraDataError


# --- inputs -----------------------------------------------------------------------------------

#: The environment variable that raises (or lowers) the largest input file read, in MB.
MAX_INPUT_ENV = "ALOHAMORA_MAX_INPUT_MB"
#: The largest input file read by default, bytes (a 10-million-row CSV is 1.3 GB).
DEFAULT_MAX_INPUT = 4 * 2**30
#: Most an archive member may inflate to, as a multiple of its compressed size (a zip bomb: 1000).
MAX_RATIO = 200
#: Members smaller than this (bytes) inflated are not held to :data:`MAX_RATIO`: they cannot blow up.
RATIO_FREE = 2**20


def max_input_bytes() -> int:
    """The largest input read, bytes: ``$ALOHAMORA_MAX_INPUT_MB`` if set, else :data:`DEFAULT_MAX_INPUT`."""
    text = os.environ.get(MAX_INPUT_ENV, "").strip()
    try:
        return int(float(text) * 2**20) if text else DEFAULT_MAX_INPUT
    except ValueError:
        raise AlohamoraDataError(f"${MAX_INPUT_ENV}={text!r}: must be a number of MB") from None


def size_text(n: float) -> str:
    """``1.3 GB``, ``640 kB``: a size in bytes in words."""
    for unit, factor in (("GB", 2**30), ("MB", 2**20), ("kB", 2**10)):
        if n >= factor:
            return f"{n / factor:.3g} {unit}"
    return f"{int(n)} bytes"


_KINDS = ((stat.S_ISFIFO, "a named pipe (FIFO)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a folder"))


def _kind(mode: int) -> str:
    return next((what for test, what in _KINDS if test(mode)), "not a regular file")


def link_problem(path: Path) -> str | None:
    """What is wrong with ``path`` as a symbolic link (a loop, a broken link), or None."""
    if not path.is_symlink() or path.exists():
        return None
    try:
        os.stat(path)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            return "is a symbolic link that loops back on itself"
    return f"is a broken symbolic link (to {os.readlink(path)}, which does not exist)"


def input_problem(path) -> str | None:
    """Why ``path`` is not a regular file to read (a pipe, a device, a folder, a link to one, missing), or None."""
    path = Path(path)
    try:
        mode = os.stat(path).st_mode
    except OSError as exc:
        return link_problem(path) or ("does not exist" if exc.errno == errno.ENOENT
                                      else f"cannot be read ({exc.strerror or exc})")
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode) and not path.is_symlink():
        return "is a folder, not a file"
    link = f"is a symbolic link to {os.path.realpath(path)}, which is " if path.is_symlink() else "is "
    return link + _kind(mode) + ", not a regular file"


def open_input(path, what: str = "a file", limit: int | None = None):
    """``path`` opened to read (binary), refused unless a regular file of at most ``limit`` bytes.

    The file is opened without blocking and checked on its descriptor, so that a named pipe
    swapped in after a check cannot hang the read. ``limit`` defaults to :func:`max_input_bytes`.
    """
    path = Path(path)
    problem = input_problem(path)
    if problem:
        raise AlohamoraDataError(f"{path}: {problem}; expected {what}")
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise AlohamoraDataError(f"{path}: cannot read the file ({exc.strerror or exc})") from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):
        os.close(fd)
        raise AlohamoraDataError(f"{path}: is {_kind(info.st_mode)}, not a regular file; expected {what}")
    if hasattr(os, "set_blocking"):
        os.set_blocking(fd, True)
    advice = _over_limit(limit, what)
    limit = max_input_bytes() if limit is None else limit
    if info.st_size > limit:
        os.close(fd)
        raise AlohamoraDataError(f"{path}: {size_text(info.st_size)}, over the {advice}")
    return os.fdopen(fd, "rb")


def _over_limit(limit: int | None, what: str) -> str:
    """The end of a message on a file too large: the user's limit (``limit`` None) can be raised, a fixed one not."""
    if limit is None:
        return (f"{size_text(max_input_bytes())} limit for {what}; raise it with ${MAX_INPUT_ENV} (MB) if the file "
                "is right")
    return f"fixed {size_text(limit)} limit for {what} (${MAX_INPUT_ENV} does not change it)"


def read_input_bytes(path, what: str = "a file", limit: int | None = None) -> bytes:
    """All bytes of ``path`` (checked by :func:`open_input`), never more than the limit."""
    advice = _over_limit(limit, what)
    with open_input(path, what, limit) as fh:
        raw = fh.read((max_input_bytes() if limit is None else limit) + 1)
    if len(raw) > (max_input_bytes() if limit is None else limit):  # grew while read
        raise AlohamoraDataError(f"{path}: over the {advice}")
    return raw


def decode_text(raw: bytes, where: str, what: str = "a text file", partial: bool = False) -> tuple[str, str]:
    """``(text, encoding)`` of ``raw``: UTF-8 (a BOM or not), UTF-16 (a BOM or not), else Windows-1252.

    Bytes that are none of these (a NUL byte, control characters) are a binary file: refused.
    With ``partial``, ``raw`` is the start of a file: a character cut at its end is no error.
    """
    import codecs

    def decode(codec: str) -> str:
        return codecs.getincrementaldecoder(codec)().decode(raw, final=not partial)

    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        try:
            return decode("utf-16"), "UTF-16"
        except UnicodeDecodeError:
            raise AlohamoraDataError(f"{where}: starts like UTF-16 but is not; expected {what}") from None
    head = raw[:65536]
    for order, zeros in (("le", head[1::2]), ("be", head[0::2])):  # UTF-16 without its BOM: every other byte 0
        if len(head) >= 4 and zeros.count(0) > 0.9 * len(zeros):
            try:
                return decode(f"utf-16-{order}"), f"UTF-16-{order.upper()}"
            except UnicodeDecodeError:
                break
    controls = sum(b < 32 and b not in b"\t\n\r\x0c" for b in head)
    if b"\x00" in head or controls > len(head) // 100 + 1:
        raise AlohamoraDataError(f"{where}: a binary file, not text ({controls} control bytes in its first "
                                 f"{len(head)}); expected {what}")
    try:
        return decode("utf-8-sig"), "UTF-8"
    except UnicodeDecodeError as exc:
        first = exc.start
    try:
        return decode("cp1252"), "Windows-1252"
    except UnicodeDecodeError:
        raise AlohamoraDataError(f"{where}: neither UTF-8 (byte {first}: {raw[first:first + 1]!r}) nor "
                                 f"Windows-1252; save it as UTF-8 (expected {what})") from None


def read_input_text(path, what: str = "a text file", limit: int | None = None) -> str:
    """The text of ``path`` (:func:`open_input`, :func:`decode_text`); another encoding than UTF-8 is said."""
    text, encoding = decode_text(read_input_bytes(path, what, limit), str(path), what)
    if encoding not in ("UTF-8",):
        warnings.warn(f"{path}: read as {encoding} (not UTF-8)", UserWarning, stacklevel=2)
    return text


@contextlib.contextmanager
def open_zip(path, what: str = "a zip archive", limit: int | None = None):
    """``path`` opened as a :class:`zipfile.ZipFile` (a context), every member checked from its header first:
    at most ``limit`` bytes inflated (all members together), at most :data:`MAX_RATIO` times its compressed size."""
    limit = max_input_bytes() if limit is None else limit
    with open_input(path, what, limit) as fh:
        try:
            z = zipfile.ZipFile(fh)
        except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
            raise AlohamoraDataError(f"{path}: not a readable zip file ({exc}); expected {what}") from None
        with z:
            total = 0
            for info in z.infolist():
                total += info.file_size
                if info.file_size > RATIO_FREE and info.file_size > MAX_RATIO * max(info.compress_size, 1):
                    raise AlohamoraDataError(
                        f"{path}: member {info.filename} would inflate {size_text(info.compress_size)} to "
                        f"{size_text(info.file_size)} ({info.file_size / max(info.compress_size, 1):.0f} times, "
                        f"more than the {MAX_RATIO} any recording needs): a zip bomb, not read")
                if total > limit:
                    raise AlohamoraDataError(f"{path}: its members inflate to over {size_text(limit)} (the limit "
                                             f"for {what}); raise it with ${MAX_INPUT_ENV} (MB) if it is right")
            yield z


def read_member(z: zipfile.ZipFile, name: str, where) -> bytes:
    """The inflated bytes of member ``name`` of an archive from :func:`open_zip`, never more than its
    header announced; a corrupt member is the library's error naming ``where`` and the member."""
    info = z.getinfo(name)
    try:
        with z.open(info) as fh:
            raw = fh.read(info.file_size + 1)
    except Exception as exc:  # BadZipFile (a CRC), zlib.error, EOFError, NotImplementedError (a method): all corrupt
        raise AlohamoraDataError(f"{where}: member {name} is corrupt ({type(exc).__name__}: {exc})") from None
    if len(raw) > info.file_size:
        raise AlohamoraDataError(f"{where}: member {name} holds more than its header's {info.file_size} bytes")
    return raw


# --- outputs ----------------------------------------------------------------------------------


def _real(path) -> Path:
    """``path`` absolute, with every symbolic link it passes through followed (as far as they exist)."""
    return Path(os.path.realpath(os.path.abspath(path)))


def is_data_layout(folder: Path) -> bool:
    """Whether ``folder`` is in the course's data layout (a ``Train/IMU`` or a ``Test/IMU`` in it)."""
    return (folder / "Train" / "IMU").is_dir() or (folder / "Test" / "IMU").is_dir()


def kind_of(path: Path) -> str:
    """What ``path`` is, for a message: ``"a regular file"``, ``"a socket"``, ``"a named pipe (FIFO)"``, ...
    (links followed)."""
    mode = os.stat(path).st_mode
    return "a regular file" if stat.S_ISREG(mode) else _kind(mode)


def validate_output_place(out, inputs=(), roots=(), regenerate: bool = False) -> None:
    """Refuse an output ``out`` that is one of ``inputs`` or lies inside one of ``roots`` or inside any
    folder in the course's data layout (``Train/IMU``, ``Test/IMU``), paths resolved with links followed.

    Nothing is ever written into the user's data, and ``--force`` does not change that. With
    ``regenerate`` (``synthesize``), ``out`` may be a data folder that ``synthesize`` made itself.
    """
    target = _real(out)
    for item in inputs:
        if item is not None and _real(item) == target:
            raise AlohamoraDataError(f"{out}: is an input of this run ({item}); the output must go elsewhere "
                                     "(--force never overwrites an input)")
    named = [r for r in roots if r is not None]
    for root in named:
        real = _real(root)
        if (target == real or real in target.parents) and not (regenerate and target == real):
            raise AlohamoraDataError(f"{out}: inside the {'input' if root in inputs else 'data'} folder {real}; "
                                     "write the output somewhere else")
    for folder in [target, *target.parents]:
        if folder.is_dir() and is_data_layout(folder):
            if regenerate and folder == target:
                if (folder / SYNTHETIC_MARKER).is_file():  # the default data's own marker: made by synthesize
                    continue
            raise AlohamoraDataError(f"{out}: inside the data folder {folder}; write the output somewhere else")



def _nearest_existing(path: Path) -> Path:
    """``path`` or its nearest ancestor that exists (``path`` made absolute)."""
    path = Path(os.path.abspath(path))
    while not path.exists() and not path.is_symlink() and path != path.parent:
        path = path.parent
    return path


def _check_parent(out: Path, holder: Path) -> None:
    """``holder``, the folder that will hold ``out``, must be (or become) a writable folder."""
    existing = _nearest_existing(holder)
    if link_problem(existing):
        raise AlohamoraDataError(f"{out}: cannot write there: {existing} {link_problem(existing)}")
    if not existing.is_dir():
        raise AlohamoraDataError(f"{out}: cannot write there: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise AlohamoraDataError(f"{out}: cannot write there: the folder {existing} is read-only for this user")


def validate_output_file(out: Path, force: bool, suffix: str) -> None:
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


def validate_output_folder(out: Path) -> None:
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
    remove_stale_parts(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f"{part_prefix(path)}", suffix=".part")
    except OSError as exc:  # a read-only folder, a missing one: the output named, not the hidden file
        raise AlohamoraDataError(f"{path}: cannot write it ({exc.strerror or exc})") from None
    try:
        try:
            with os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"encoding": "utf-8"})) as fh:
                write(fh)
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as exc:  # a full disk, a quota: nothing half-written is left (the finally below)
            raise AlohamoraDataError(f"{path}: cannot write it ({exc.strerror or exc}); nothing half-written was "
                                     "left") from None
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


def part_prefix(path: Path) -> str:
    """The start of the hidden name of ``path``'s file being written: ``.NAME.PID.`` (then any suffix)."""
    return f".{Path(path).name}.{os.getpid()}."


#: A file or folder being written: ``.NAME.PID.XXXX.part`` (:func:`write_atomic`), ``.STEM.PID.part.mp4``
#: (an animation), ``.NAME.PID.part`` (a folder being filled); the process id says whose.
_PART = re.compile(r"^\.(?P<name>.+?)\.(?P<pid>\d+)\.(?:[^.]*\.)?part(?:\.[A-Za-z0-9]+)?$")


#: A half-written file named before the process id was in the name (``.NAME.XXXXXXXX.part``), and the age
#: (s) past which it is taken for a leftover: no write of one file takes an hour.
_OLD_PART, OLD_PART_AGE = re.compile(r"^\..+\.[A-Za-z0-9_]{8}\.part$"), 3600.0


def _stale(entry: Path) -> bool:
    """A half-written file whose writer is gone (or, named without a process id, over an hour old)."""
    import time

    m = _PART.match(entry.name)
    if m:
        return not _alive(int(m.group("pid")))
    try:
        return bool(_OLD_PART.match(entry.name)) and time.time() - entry.lstat().st_mtime > OLD_PART_AGE
    except OSError:
        return False


def remove_stale_parts(path: Path) -> None:
    """Remove, loudly, the hidden half-written files of ``path`` (or of its stem, any suffix) left beside it
    by a run that was killed; those of a run still alive are left alone."""
    path = Path(path)
    try:
        entries = [e for e in path.parent.iterdir() if e.name.startswith((f".{path.name}.", f".{path.stem}."))]
    except OSError:
        return
    stale = sorted(e for e in entries if _stale(e))
    for entry in stale:
        _remove(entry)
    if stale:
        warnings.warn(f"{path.parent}: removed {len(stale)} half-written file(s) left by a run that was killed: "
                      + ", ".join(e.name for e in stale[:3]) + (", ..." if len(stale) > 3 else ""), stacklevel=3)


def _remove(entry: Path) -> None:
    import shutil
    if entry.is_dir() and not entry.is_symlink():
        shutil.rmtree(entry, ignore_errors=True)
    else:
        with contextlib.suppress(FileNotFoundError):
            entry.unlink()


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
            try:
                with os.fdopen(fd, "w") as fh:
                    fh.write(str(os.getpid()))
            except OSError as exc:  # a full disk: no lock left behind that would hold the folder
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(self.path)
                raise AlohamoraDataError(f"{self.path.parent}: cannot write there ({exc.strerror or exc})") from None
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
    validate_output_folder(out)
    made = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    with FolderLock(out):
        if not force and not (out / marker).is_file():
            if any(p.name != FolderLock.NAME for p in out.iterdir()):
                raise AlohamoraDataError(f"{out}: not empty and not made by '{command}'; choose another folder "
                                         "or pass --force")
        _remove_leftovers(out)
        write_text(out / marker, f"Written by 'python -m alohamora_lib {command}'; safe to overwrite.\n")
        try:
            yield out
        except BaseException:
            if made and {p.name for p in out.iterdir()} <= {marker, FolderLock.NAME}:
                (out / marker).unlink()  # a folder made for a run that failed: not left behind, empty
                os.unlink(out / FolderLock.NAME)
                os.rmdir(out)
            raise


def move_in(staging: Path, out: Path) -> None:
    """The entries of ``staging`` (a complete output, beside ``out`` on its disk) replace all of ``out``'s
    but its lock, one rename each: a reader sees each file old or new, never half-written.

    Called under ``out``'s lock (:func:`claimed_folder`); ``staging`` is removed."""
    import shutil

    try:
        new = {p.name for p in staging.iterdir()}
        for entry in sorted(out.iterdir()):
            if entry.name != FolderLock.NAME and entry.name not in new:
                _remove(entry)
        for name in sorted(new):
            target = out / name
            if target.is_dir() and not target.is_symlink():
                old = out / f"{part_prefix(target)}old.part"
                os.replace(target, old)  # a folder cannot be renamed onto a full one: the old one aside first
                os.replace(staging / name, target)
                shutil.rmtree(old, ignore_errors=True)
            else:
                os.replace(staging / name, target)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def staging_folder(out: Path) -> Path:
    """A new hidden folder beside ``out`` (``.NAME.PID.part``, on its disk), to be filled and moved in."""
    out = Path(os.path.abspath(out))
    out.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_parts(out)
    staging = out.parent / f"{part_prefix(out)}part"
    staging.mkdir()
    return staging


def _remove_leftovers(out: Path) -> None:
    """Remove, loudly, the half-written files (``.NAME.PID.XXXX.part``, ``.NAME.PID.part.mp4``, any suffix)
    and half-filled folders that a killed run left in ``out``.

    Called under the folder's lock: no other run is writing there, so every such file is a leftover.
    """
    leftovers = sorted(p for p in out.rglob(".*part*") if _PART.match(p.name) or p.name.endswith(".part"))
    leftovers = [p for p in leftovers if not any(q in leftovers for q in p.parents)]
    for path in leftovers:
        _remove(path)
    if leftovers:
        shown = ", ".join(str(p.relative_to(out)) for p in leftovers[:3]) + (", ..." if len(leftovers) > 3 else "")
        warnings.warn(f"{out}: removed {len(leftovers)} half-written file(s) left by a run that was killed: {shown}",
                      stacklevel=3)
