"""Model stage, the committed model files: where they are and whether a file is one, unchanged.

The bundled URDFs are validated by the test suite (``tests/model/test_bundled.py``), so a load
of one of them, byte for byte as committed (``models/urdf/SHA256SUMS``), skips yourdfpy's
validation (and its 0.35 s import of trimesh). Any other file, an edited bundled one included,
is always validated.
"""

import functools
import hashlib
from importlib import resources
from pathlib import Path


def models_root() -> Path:
    """The folder of the bundled models (``urdf/``, ``mjcf/``, ``xacro/``).

    In an installed wheel it is the package's ``pm_dhj/models`` (the repository's top-level
    ``models/`` shipped inside the package, ``pyproject.toml``), found through
    :mod:`importlib.resources`; in a checkout or an editable install, ``<repo>/models``.
    """
    package = Path(str(resources.files("pm_dhj")))
    shipped = package / "models"
    return shipped if (shipped / "urdf").is_dir() else package.parent / "models"


MODELS_DIR = models_root() / "urdf"
MJCF_DIR = MODELS_DIR.parent / "mjcf"
MANIFEST = MODELS_DIR / "SHA256SUMS"
"""``sha256sum`` lines of the committed URDFs (``cd models/urdf && sha256sum *.urdf``)."""


@functools.cache
def committed_hashes(manifest: Path = MANIFEST) -> dict:
    """File name -> SHA-256 (hex) of the committed URDFs; empty if the manifest is missing."""
    try:
        lines = Path(manifest).read_text().splitlines()
    except OSError:
        return {}
    return {name.lstrip("*"): digest for digest, name in (line.split() for line in lines if line)}


def sha256(path: Path) -> str:
    """The SHA-256 (hex) of the file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def is_committed(path: Path, folder: Path = MODELS_DIR) -> bool:
    """True where ``path`` is a bundled URDF of ``folder``, unchanged since it was committed."""
    path = Path(path).resolve()
    if path.parent != Path(folder).resolve():
        return False
    expected = committed_hashes(Path(folder) / MANIFEST.name).get(path.name)
    return expected is not None and expected == sha256(path)


__all__ = [
    "MANIFEST",
    "MJCF_DIR",
    "MODELS_DIR",
    "committed_hashes",
    "is_committed",
    "models_root",
    "sha256",
]
