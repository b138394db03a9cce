"""Where the gallery scripts write their images (a helper, not an example itself).

Each script in this directory writes its figures into the directory given as its first
argument, else into ``$VARBEAM_GALLERY_DIR``, else into ``docs/images/gallery/`` of the
repository (the images the README and the documentation show)::

    python examples/plot_spin_up.py /tmp/gallery
    VARBEAM_GALLERY_DIR=/tmp/gallery python examples/plot_spin_up.py
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

#: The repository's gallery images (shown by the README and the documentation).
DEFAULT = Path(__file__).resolve().parents[1] / "docs" / "images" / "gallery"


def output_directory() -> Path:
    """The directory the images go to (created if missing)."""
    if len(sys.argv) > 1:
        directory = Path(sys.argv[1])
    elif os.environ.get("VARBEAM_GALLERY_DIR"):
        directory = Path(os.environ["VARBEAM_GALLERY_DIR"])
    else:
        directory = DEFAULT
    directory.mkdir(parents=True, exist_ok=True)
    return directory
