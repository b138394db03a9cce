"""Sphinx configuration of the varbeam documentation.

Build with ``sphinx-build docs docs/_build`` (``-W --keep-going`` to treat warnings as
errors, as the test suite does). The gallery (``examples/``) is run by sphinx-gallery
at build time; its scripts write their images into ``$VARBEAM_GALLERY_DIR``
(``docs/images/gallery/`` by default, the images the README shows), and
:mod:`gallery_images` puts each image into the gallery page after the code that made it.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE / "_ext"))
os.environ.setdefault("VARBEAM_GALLERY_DIR", str(HERE / "images" / "gallery"))

from varbeam import __version__  # noqa: E402

project = "varbeam"
author = "varbeam developers"
copyright = "varbeam developers"
release = version = __version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx_gallery.gen_gallery",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
# compare/ holds the Markdown tables `varbeam compare` writes (linked, not pages);
# images/ only images
exclude_patterns = ["_build", "_ext", "compare", "images", "**/.ipynb_checkpoints"]

myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": False}
napoleon_google_docstring = False
napoleon_numpy_docstring = True
# return types as text: a NumPy "Returns" type such as "list of (label, SimulationResult)"
# would otherwise be parsed into cross-references, and "label" is ambiguous
napoleon_use_rtype = False
# NumPy-style type names ("ndarray, shape (n,)", "float or None") are prose, not
# cross-reference targets: do not resolve them
nitpicky = False

sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    # the helper that picks the output directory is not an example
    "ignore_pattern": r"(__init__|gallery_output)\.py",
    "within_subsection_order": "FileNameSortKey",
    "image_scrapers": ("gallery_images.scrape",),
    "reset_modules": ("gallery_images.reset",),
    "download_all_examples": False,
    "show_memory": False,
    "remove_config_comments": True,
}

html_theme = "furo"
html_title = f"varbeam {release}"
