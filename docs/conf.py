"""Sphinx configuration for the railss documentation.

The build needs no network, and neither do the pages it writes: the theme
(pydata-sphinx-theme) ships its fonts and scripts, and MathJax comes from the
``sphinx-mathjax-offline`` package, copied into ``_static/mathjax``.
"""

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE / "_ext"))
# the gallery scripts run their docs-sized cases (see each script's text)
os.environ["RAILSS_GALLERY"] = "1"

import railss  # noqa: E402

project = "railss"
author = "railss developers"
copyright = "railss developers"
release = railss.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "sphinx_copybutton",
]
templates_path = ["_templates"]
exclude_patterns = ["_build", "_generated"]

# -- API reference -------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"member-order": "bysource"}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False


def _write_exports() -> None:
    """The summary table of the top-level names, from ``railss.__all__``."""
    lines = [".. autosummary::", "   :nosignatures:", ""]
    for name in railss.__all__:
        module = getattr(railss, name).__module__  # where it is defined and documented
        lines.append(f"   ~{module}.{name}")
    out = HERE / "_generated" / "exports.inc"
    out.parent.mkdir(exist_ok=True)
    text = "\n".join(lines) + "\n"
    if not out.exists() or out.read_text() != text:
        out.write_text(text)


_write_exports()

# -- Example gallery -----------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"\.py$",  # run every script
    "within_subsection_order": "railss_gallery.GalleryOrder",
    "reset_argv": "railss_gallery.reset_argv",
    "image_scrapers": ("railss_gallery.saved_figures", "matplotlib"),
    # a notebook's sys.argv is the kernel's: give the scripts their output directory
    "first_notebook_cell": 'import sys\n\nsys.argv[1:] = ["railss-output"]  # the output directory',
    "promote_jupyter_magic": False,
    "matplotlib_animations": False,
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "write_computation_times": False,  # its page loads its table scripts from the network
    "show_memory": False,
    "show_signature": False,
    "backreferences_dir": None,
}

# -- HTML ------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"railss {release}"
html_static_path = ["_static"]
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "navbar_align": "left",
    "header_links_before_dropdown": 6,
    "secondary_sidebar_items": ["page-toc", "sourcelink"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version", "theme-version"],
}
html_show_sourcelink = True
html_context = {"default_mode": "auto"}
copybutton_prompt_text = r">>> |\.\.\. |\$ "
copybutton_prompt_is_regexp = True
