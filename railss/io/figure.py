"""Saving a figure whole or not at all, in a format and size that the path asks for."""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from ..errors import InputError
from .output import (
    FIGURE_FORMATS,
    MAX_RASTER_PIXELS,
    RASTER_FORMATS,
    atomic_path,
    check_output_file,
    output_errors,
)

__all__ = ["check_figure_path", "save_figure"]


def check_figure_path(path: str | os.PathLike, option: str = "path") -> str:
    """Check, before any work, that a figure can be written at ``path``.

    The suffix must be one of :data:`~railss.io.output.FIGURE_FORMATS` and the rules of
    :func:`~railss.io.output.check_output_file` hold.

    Parameters
    ----------
    path : path
        The figure file.
    option : str
        The option (or argument) named in errors.

    Returns
    -------
    str
        The format (the suffix without its dot, lower case).

    """
    check_output_file(path, option)
    fmt = Path(path).suffix[1:].lower()
    if fmt not in FIGURE_FORMATS:
        rule = f"must end in a figure suffix ({', '.join(f'.{k}' for k in FIGURE_FORMATS)})"
        raise InputError(option, os.fsdecode(os.fspath(path)), rule)
    return fmt


def _check_raster(fig, fmt: str, dpi) -> None:
    """Refuse a raster figure whose pixel buffer would exceed the limit.

    The limit is :data:`~railss.io.output.MAX_RASTER_PIXELS`.
    """
    if fmt not in RASTER_FORMATS:
        return
    if dpi is None or dpi == "figure":
        dpi = fig.get_dpi()
    width, height = fig.get_size_inches()
    pixels = float(width) * float(height) * float(dpi) ** 2
    if not pixels <= MAX_RASTER_PIXELS:
        raise InputError(
            "dpi",
            dpi,
            f"gives a {width:g} x {height:g} in figure of {pixels / 1e6:.3g} Mpixel; "
            f"at most {MAX_RASTER_PIXELS / 1e6:g} Mpixel",
        )


def save_figure(
    fig, path: str | os.PathLike, *, format: str | None = None, option: str | None = None, **kw
) -> Path:
    """Save a matplotlib figure to ``path`` whole or not at all.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (not closed here).
    path : path
        Target file; its suffix gives the format unless ``format`` is given.
    format : {'png', 'pdf', 'svg'}, optional
        Passed to ``savefig`` explicitly (the temporary file has another suffix).
    option : str, optional
        When given, an :class:`OSError` while writing becomes an
        :class:`~railss.errors.InputError` naming this option and the path.
    **kw
        Further ``savefig`` arguments, e.g. ``dpi``.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InputError
        For an unknown format, a raster image above :data:`~railss.io.output.MAX_RASTER_PIXELS`
        (named ``dpi``) or a target that cannot be written.
    """
    fmt = (format or Path(path).suffix.lstrip(".")).lower()
    if fmt not in FIGURE_FORMATS:
        raise InputError(
            option or "path",
            os.fsdecode(os.fspath(path)),
            f"must end in .{', .'.join(FIGURE_FORMATS)}",
        )
    _check_raster(fig, fmt, kw.get("dpi"))
    guard = output_errors(option, path) if option else contextlib.nullcontext()
    with guard, atomic_path(path, option=option or "path") as tmp:
        fig.savefig(tmp, format=fmt, **kw)
    return Path(path)
