"""Writing output files whole or not at all, and naming the option when that fails.

Every file railss writes goes through a temporary file next to the target,
renamed onto it once complete (:func:`atomic_path`); a directory of several
files (a report, the paper's figures) through a hidden temporary directory
(:func:`atomic_dir`).  A failed or interrupted write leaves the earlier output
intact and no temporary file behind.

A target file (:func:`check_output_file`) is a non-empty path, an existing
regular file or none (never a directory, device, FIFO, socket or symbolic
link), with a name that fits, in a writable directory.  Every :class:`OSError`
while writing becomes an InputError naming the option (:func:`output_errors`).
Nothing here imports matplotlib.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import stat
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

from ..errors import InputError
from .held import signals_held


def json_text(payload: object) -> str:
    """Standard JSON text of a payload, indented, ending with a newline.

    Strict: a non-finite number (``inf``, ``nan``) raises :class:`ValueError`
    instead of being written as ``Infinity`` / ``NaN``, which JSON does not
    have.  railss bounds its inputs so that every accepted input gives finite
    results, and reports a number it cannot give as ``null``.

    Parameters
    ----------
    payload : object
        A JSON-serialisable value.

    Returns
    -------
    str
    """
    import json

    return json.dumps(payload, indent=2, allow_nan=False) + "\n"


__all__ = [
    "FIGURE_FORMATS",
    "MAX_RASTER_PIXELS",
    "OutputPathError",
    "atomic_dir",
    "atomic_path",
    "check_dir_target",
    "check_output_dir",
    "check_output_file",
    "json_text",
    "output_errors",
    "write_atomic",
]

FIGURE_FORMATS = ("png", "pdf", "svg", "eps", "ps", "jpg", "jpeg", "tif", "tiff")
"""Figure formats that :func:`~railss.io.figure.save_figure` accepts (from the file suffix)."""

RASTER_FORMATS = ("png", "jpg", "jpeg", "tif", "tiff")  # drawn into a width x height x 4 buffer

MAX_RASTER_PIXELS = 50_000_000
"""Largest raster figure :func:`~railss.io.figure.save_figure` draws (50 Mpixel, a 200 MB
buffer)."""

_KINDS = {stat.S_IFLNK: "a symbolic link (railss does not write through links)",
          stat.S_IFDIR: "a directory", stat.S_IFCHR: "a character device",
          stat.S_IFBLK: "a block device", stat.S_IFIFO: "a FIFO",
          stat.S_IFSOCK: "a socket"}  # fmt: skip
_PREFIX_CHARS = 32  # of the target's name in a temporary name: a long name must still fit


class OutputPathError(InputError, OSError):
    """A target that railss refuses to write (an :class:`InputError` and an :class:`OSError`).

    Being an :class:`OSError`, :func:`output_errors` renames it to its option.

    Parameters
    ----------
    name, value, rule : str, object, str
        The option, the path and the rule broken, as for :class:`InputError`.
    """


def _path_problem(text: str, *, directory: bool = False) -> str | None:
    """The rule a target path breaks by its spelling alone, or ``None``."""
    if text == "":
        return "must not be empty"
    if "\0" in text:
        return "must not contain a NUL character"
    if not directory and (
        text.endswith((os.sep, os.altsep or os.sep)) or Path(text).name in ("", "..")
    ):
        return "must name a file, not a directory (it ends in a separator, '.' or '..')"
    try:
        encoded = os.fsencode(text)
    except UnicodeError:
        return "cannot be written: the name cannot be encoded for the file system"
    if len(encoded) + 2 * _PREFIX_CHARS >= 4096:  # PATH_MAX, with room for a temporary name
        return f"cannot be written: the path is {len(encoded)} bytes long (at most about 4000)"
    folder = os.path.dirname(text) or "."
    try:
        limit = os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        limit = 255
    size = len(os.fsencode(os.path.basename(text.rstrip(os.sep)) or text))
    if size > limit:
        return f"cannot be written: the file name is {size} bytes long (at most {limit})"
    return None


def _path_text(path: object, option: str) -> str:
    """The text of a path given as ``str``, ``bytes`` or :class:`os.PathLike`, else an error."""
    try:
        return os.fsdecode(os.fspath(path))
    except TypeError:
        raise OutputPathError(option, path, "must be a path (str or os.PathLike)") from None


def _file_problem(path: str | os.PathLike) -> tuple[str | None, os.stat_result | None]:
    """The rule a target file breaks (or ``None``) and the target's status if it exists."""
    text = os.fsdecode(os.fspath(path))
    problem = _path_problem(text)
    if problem:
        return problem, None
    try:
        st = os.lstat(text)
    except FileNotFoundError:
        st = None
    except NotADirectoryError:
        return "cannot be written: a part of the path is not a directory", None
    except OSError as exc:
        return f"cannot be written: {exc.strerror or exc}", None
    if st is not None and not stat.S_ISREG(st.st_mode):
        kind = _KINDS.get(stat.S_IFMT(st.st_mode), "not a regular file")
        return f"cannot be written: is {kind}", st
    folder = os.path.dirname(text) or "."
    try:  # a parent that is a file made lstat fail above (ENOTDIR)
        os.stat(folder)
    except OSError as exc:
        return f"cannot be written: its directory {folder!r}: {exc.strerror or exc}", st
    if not os.access(folder, os.W_OK | os.X_OK):
        return f"cannot be written: its directory {folder!r} is not writable", st
    return None, st


def check_output_file(path: str | os.PathLike, option: str = "path") -> Path:
    """Check, before any work, that a file can be written (created or replaced) at ``path``.

    The rules are those of the module docstring.

    Parameters
    ----------
    path : path
        The target file.
    option : str
        The option (or argument) named in errors.

    Returns
    -------
    Path
        ``path``.
    """
    text = _path_text(path, option)
    problem, _ = _file_problem(text)
    if problem:
        raise OutputPathError(option, text, problem)
    return Path(text)


def _new_mode(bits: int) -> int:
    """The permissions of an ordinary new file (0o666) or directory (0o777): the umask applied."""
    umask = os.umask(0)
    os.umask(umask)
    return bits & ~umask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, *, option: str = "path") -> Iterator[Path]:
    """A temporary path next to ``path``, renamed onto it when the block succeeds.

    ``path`` is checked by :func:`check_output_file` before the block and again
    just before the rename.  On any error or interruption the temporary file
    is removed and ``path`` is left as it was.  A replaced file keeps its
    permissions; a new one gets those of an ordinary new file.

    Parameters
    ----------
    path : path
        The target file.
    option : str
        The option (or argument) named when the target breaks a rule.

    Yields
    ------
    Path
        The temporary file to write.

    """
    path = check_output_file(path, option)
    _, st = _file_problem(path)
    prefix = f".{path.name[:_PREFIX_CHARS]}."
    tmp = None
    try:
        with signals_held():  # the file exists only once its name is known here
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=prefix, suffix=".tmp")
            os.close(fd)
        os.chmod(tmp, stat.S_IMODE(st.st_mode) if st is not None else _new_mode(0o666))
        yield Path(tmp)
        with signals_held():
            check_output_file(path, option)  # it may have changed meanwhile
            os.replace(tmp, path)
    except BaseException:
        if tmp is not None:
            with signals_held(), contextlib.suppress(OSError):
                os.unlink(tmp)
        raise


def write_atomic(path: str | os.PathLike, data: str | bytes, *, option: str | None = None) -> Path:
    """Write a text or bytes file whole or not at all (see :func:`atomic_path`).

    Parameters
    ----------
    path : path
        The target file.
    data : str or bytes
        The content (text is written as UTF-8).
    option : str, optional
        When given, every :class:`OSError` (a full disk, a refused target)
        becomes an :class:`~railss.errors.InputError` naming this option.

    Returns
    -------
    Path
        ``path``.
    """
    mode = "wb" if isinstance(data, bytes) else "w"
    path = _path_text(path, option or "path")  # its text as given (bytes too); checked below
    guard = output_errors(option, path) if option else contextlib.nullcontext()
    with (
        guard,
        atomic_path(path, option=option or "path") as tmp,
        open(tmp, mode, **({} if mode == "wb" else {"encoding": "utf-8", "newline": ""})) as fh,
    ):
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    return Path(path)


@contextlib.contextmanager
def output_errors(option: str, path: str | os.PathLike) -> Iterator[None]:
    """Turn an :class:`OSError` raised in the block into an :class:`InputError`.

    The error names the option (or argument) that gave the location and the
    path, e.g. ``--csv = '/proc/a.csv': cannot be written: No such file or directory``.
    A refused target (:class:`OutputPathError`) is renamed to ``option``.

    Parameters
    ----------
    option : str
        The option (or argument) named in the error.
    path : path
        The location named in the error.

    Yields
    ------
    None
    """
    try:
        yield
    except OutputPathError as exc:
        raise OutputPathError(option, exc.value, exc.rule) from None
    except OSError as exc:
        reason = exc.strerror or str(exc) or type(exc).__name__
        raise OutputPathError(
            option, os.fsdecode(os.fspath(path)), f"cannot be written: {reason}"
        ) from exc


def check_output_dir(out: str | os.PathLike, option: str = "out_dir") -> None:
    """Check that ``out`` is a directory or can be created as one (nothing is created).

    Parameters
    ----------
    out : path
        The directory.
    option : str
        The name given in errors (``--out`` on the command line).

    Raises
    ------
    InputError
        When ``out`` is empty or not a directory, or its nearest existing
        ancestor is not a writable directory.
    """
    text = _path_text(out, option)
    problem = _path_problem(text, directory=True)
    if problem:
        raise OutputPathError(option, text, problem)
    out = Path(out)
    with output_errors(option, out):
        if out.exists() and not out.is_dir():
            raise InputError(option, str(out), "cannot be written: is not a directory")
        probe = out.absolute()
        while not probe.exists():
            if probe.is_symlink():  # a dangling link
                raise InputError(option, str(out), f"cannot be written: {probe} is a broken link")
            probe = probe.parent
    if not probe.is_dir():
        raise InputError(option, str(out), f"cannot be written: {probe} is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise InputError(option, str(out), f"cannot be written: {probe} is not writable")


def check_dir_target(
    path: str | os.PathLike,
    *,
    option: str = "path",
    replaceable: Callable[[Path], bool] | None = None,
    kind: str = "an earlier output",
) -> Path:
    """Check, before any work, that :func:`atomic_dir` may build ``path``.

    ``path`` must be absent, an empty directory, or a directory that
    ``replaceable`` accepts; not a symbolic link, not the current directory
    or one holding it; its parent must exist and be writable.

    Parameters
    ----------
    path, option, replaceable, kind
        As for :func:`atomic_dir`.

    Returns
    -------
    Path
        The absolute target.
    """
    text = _path_text(path, option)
    problem = _path_problem(text, directory=True)
    if problem:
        raise OutputPathError(option, text, problem)
    out = Path(text).absolute()
    with output_errors(option, text):
        _check_replaceable(out, option, replaceable, kind)
    return out


def _check_replaceable(
    out: Path, option: str, replaceable: Callable[[Path], bool] | None, kind: str
) -> None:
    """``out`` is absent, an empty directory, or a directory that ``replaceable`` accepts."""
    if out.parent == out or Path.cwd().is_relative_to(out):
        raise OutputPathError(option, str(out), "must not be the current directory or hold it")
    if not out.parent.is_dir():
        raise OutputPathError(
            option, str(out), "cannot be written: its parent directory must exist"
        )
    if not os.access(out.parent, os.W_OK | os.X_OK):
        raise OutputPathError(option, str(out), f"cannot be written: {out.parent} is not writable")
    if out.exists() or out.is_symlink():
        if not out.is_dir() or out.is_symlink():
            raise OutputPathError(option, str(out), "exists and is not a directory")
        if any(out.iterdir()) and not (replaceable is not None and replaceable(out)):
            raise OutputPathError(
                option, str(out), f"exists and is not {kind}; use a new or empty directory"
            )


@contextlib.contextmanager
def atomic_dir(
    path: str | os.PathLike,
    *,
    option: str = "path",
    replaceable: Callable[[Path], bool] | None = None,
    kind: str = "an earlier output",
) -> Iterator[Path]:
    """A hidden temporary directory next to ``path``, renamed onto it when the block succeeds.

    The target is checked by :func:`check_dir_target` before the block and
    again just before the swap; an earlier output that ``replaceable``
    accepts is replaced whole.  On any error or interruption the temporary
    directory is removed and the target is left as it was.

    Parameters
    ----------
    path : path
        The target directory; its parent must exist.
    option : str
        The name given in errors about ``path`` (``--out`` on the command line);
        an :class:`OSError` while creating or swapping the directory becomes
        an :class:`~railss.errors.InputError` naming it.
    replaceable : callable, optional
        ``replaceable(path) -> bool``: whether a non-empty directory may be
        replaced.
    kind : str
        What ``replaceable`` accepts, for the error message
        (``"a railss report"``).

    Yields
    ------
    Path
        The temporary directory to fill.

    """
    out = check_dir_target(path, option=option, replaceable=replaceable, kind=kind)
    # the working directory first: an unwritable location fails before any work
    tmp = None
    try:
        with output_errors(option, out), signals_held():  # its name is known once it exists
            prefix = f".{out.name[:_PREFIX_CHARS]}."
            tmp = Path(tempfile.mkdtemp(prefix=prefix, suffix=".tmp", dir=out.parent))
        yield tmp
        with output_errors(option, out), signals_held():
            os.chmod(tmp, _new_mode(0o777))
            _check_replaceable(out, option, replaceable, kind)
            _swap_dir(tmp, out)
    except BaseException:
        if tmp is not None:
            with signals_held():
                shutil.rmtree(tmp, ignore_errors=True)
        raise


def _swap_dir(tmp: Path, out: Path) -> None:
    """Rename ``tmp`` onto ``out``; an existing ``out`` is moved aside first, then removed."""
    if not out.exists():
        os.rename(tmp, out)
        return
    old = Path(
        tempfile.mkdtemp(prefix=f".{out.name[:_PREFIX_CHARS]}.", suffix=".old", dir=out.parent)
    )
    os.rmdir(old)
    os.rename(out, old)
    try:
        os.rename(tmp, out)
    except BaseException:
        os.rename(old, out)
        raise
    shutil.rmtree(old, ignore_errors=True)
