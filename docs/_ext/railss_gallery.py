"""The example gallery's hooks: each script's output directory, its written figures, the order.

The scripts in ``examples/`` take an output directory as their first argument
and save their figures there (``save_figure``) rather than leaving them open.
For the gallery each script gets a fresh directory (:func:`reset_argv`), and
:func:`saved_figures` shows every PNG a code block wrote there.  A block that
saves no figure shows the figures it left open (sphinx-gallery's matplotlib
scraper), as the tutorial does.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from sphinx_gallery.scrapers import figure_rst

# the first examples of the gallery, in this order; the rest follow by file name
FIRST = ("plot_0_getting_started.py",)

_ROOT = Path(tempfile.gettempdir()) / f"railss-gallery-{os.getpid()}"
_seen: dict[str, set[Path]] = {}


def output_dir(src_file) -> Path:
    """The output directory of one example script."""
    return _ROOT / Path(src_file).stem


def reset_argv(gallery_conf, script_vars) -> list[str]:
    """``sys.argv[1:]`` of an example: its own, new, empty output directory."""
    out = output_dir(script_vars["src_file"])
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    _seen[str(out)] = set()
    return [str(out)]


def saved_figures(block, block_vars, gallery_conf) -> str:
    """The PNG files the code block wrote into the example's output directory."""
    out = output_dir(block_vars["src_file"])
    seen = _seen.setdefault(str(out), set())
    new = sorted(p for p in out.rglob("*.png") if p not in seen)
    seen.update(new)
    images = []
    for path, target in zip(new, block_vars["image_path_iterator"], strict=False):
        shutil.copyfile(path, target)
        images.append(target)
    if images:
        # what the block saved is what it shows: its figures still open are the same ones
        import matplotlib.pyplot as plt

        plt.close("all")
    return figure_rst(images, gallery_conf["src_dir"])


class GalleryOrder:
    """Sort key: the examples named in ``FIRST``, then the others by file name."""

    def __init__(self, src_dir):
        self.src_dir = src_dir

    def __call__(self, filename) -> tuple:
        name = Path(filename).name
        return (FIRST.index(name) if name in FIRST else len(FIRST), name)

    def __repr__(self) -> str:
        return f"<{type(self).__name__}>"
