"""Reading the user's input files: regular files only, with a size limit, as text.

Every file railss reads on a user's behalf (parameter, modal-data, track and
controller files) goes through :func:`read_input`, so that a device, a FIFO, a
directory or an endless stream is refused before anything is read.
"""

from __future__ import annotations

import os
import stat

from ..errors import InputError

__all__ = ["MAX_INPUT_BYTES", "read_input"]

MAX_INPUT_BYTES = 64 * 1024 * 1024
"""Largest input file railss reads, bytes (64 MiB)."""


def read_input(
    path: str | os.PathLike,
    *,
    option: str,
    max_bytes: int = MAX_INPUT_BYTES,
    what: str = "input file",
) -> str:
    """The text of a regular file, read whole, refused if it is anything else.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    option : str
        The parameter or command-line option that named the file; every error
        names it.
    max_bytes : int
        Size limit, bytes.
    what : str
        What the file is, for the messages (``"parameter file"``, ...).

    Returns
    -------
    str
        The file's text, decoded as UTF-8 (a leading byte-order mark removed).

    Raises
    ------
    InputError
        If the path is empty, missing or unreadable, is not a regular file (a
        directory, device, FIFO or socket), is larger than ``max_bytes``, or is
        not UTF-8 text.
    """
    try:
        text_path = os.fsdecode(path)
    except TypeError:
        raise InputError(option, path, f"must be the path of a {what}") from None
    if not text_path:
        raise InputError(option, text_path, f"cannot read a {what} from an empty path")
    try:
        info = os.stat(text_path)
    except OSError as exc:
        raise InputError(option, text_path, f"cannot read the {what} ({exc.strerror})") from None
    except ValueError as exc:  # an embedded NUL byte
        raise InputError(option, text_path, f"cannot read the {what} ({exc})") from None
    if not stat.S_ISREG(info.st_mode):
        raise InputError(option, text_path, f"must be a regular {what}, not a {_kind(info)}")
    if info.st_size > max_bytes:
        raise InputError(option, text_path, f"is larger than {max_bytes} bytes")
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        fd = os.open(text_path, flags)
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):  # swapped since the stat
                raise InputError(option, text_path, f"must be a regular {what}")
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise InputError(option, text_path, f"cannot read the {what} ({exc.strerror})") from None
    if len(data) > max_bytes:
        raise InputError(option, text_path, f"is larger than {max_bytes} bytes")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(option, text_path, f"is not UTF-8 text (byte {exc.start})") from None


def _kind(info: os.stat_result) -> str:
    mode = info.st_mode
    if stat.S_ISDIR(mode):
        return "directory"
    if stat.S_ISFIFO(mode):
        return "FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "device"
    if stat.S_ISSOCK(mode):
        return "socket"
    return "special file"
