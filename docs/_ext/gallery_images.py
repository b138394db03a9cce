"""sphinx-gallery image scraper for the varbeam gallery.

The gallery scripts draw with matplotlib's object interface (no pyplot, like varbeam
itself) and save their images into ``$VARBEAM_GALLERY_DIR``; pyplot's scraper would
see nothing. :func:`reset` (before each example) records the PNG files there, and
:func:`scrape` (after each code block) copies every PNG written or rewritten since into
the gallery page, so the page shows exactly the files the script wrote.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

_seen: dict[Path, tuple[int, int]] = {}


def _directory() -> Path:
    return Path(os.environ["VARBEAM_GALLERY_DIR"])


def _stamps() -> dict[Path, tuple[int, int]]:
    directory = _directory()
    if not directory.is_dir():
        return {}
    return {p: (p.stat().st_mtime_ns, p.stat().st_size) for p in sorted(directory.glob("*.png"))}


def reset(gallery_conf, fname, when=None) -> None:
    """Record the images present before an example runs."""
    _seen.clear()
    _seen.update(_stamps())


def scrape(block, block_vars, gallery_conf) -> str:
    """The reST that shows the images written by the block just run."""
    from sphinx_gallery.scrapers import figure_rst

    now = _stamps()
    new = [p for p, stamp in now.items() if _seen.get(p) != stamp]
    _seen.update(now)
    targets = []
    for path, target in zip(new, block_vars["image_path_iterator"], strict=False):
        shutil.copyfile(path, target)
        targets.append(target)
    return figure_rst(targets, gallery_conf["src_dir"])
