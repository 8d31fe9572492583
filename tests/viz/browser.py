"""Headless Chromium for rendering the exported Meshcat pages (kept off the network)."""

import shutil
import subprocess
import tempfile
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="chromium is not installed (.ci/run installs it)"
)
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--enable-unsafe-swiftshader",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
    "--hide-scrollbars",
]


def _run(args, budget_ms):
    with tempfile.TemporaryDirectory() as profile:
        return subprocess.run(
            [
                CHROMIUM,
                *FLAGS,
                f"--user-data-dir={profile}",
                f"--virtual-time-budget={budget_ms}",
                *args,
            ],
            capture_output=True,
            text=True,
            timeout=120,
        )


def screenshot(html, png, size=(900, 700), budget_ms=5000):
    """Render ``html`` (a file) and return the screenshot as an (h, w, 3) uint8 array."""
    _run(
        [
            f"--window-size={size[0]},{size[1]}",
            f"--screenshot={png}",
            Path(html).resolve().as_uri(),
        ],
        budget_ms,
    )
    return (mpimg.imread(png)[..., :3] * 255).round().astype(int)


def dump_dom(html, budget_ms=4000):
    return _run(["--dump-dom", Path(html).resolve().as_uri()], budget_ms).stdout


def count_color(img, rgb, tol=6, exclude=(slice(0, 170), slice(0, 310))):
    """Pixels within ``tol`` of ``rgb`` (0..1), outside the legend's corner."""
    img = img.copy()
    img[exclude] = -100
    return int(np.all(np.abs(img - np.array(rgb) * 255) <= tol, axis=-1).sum())
