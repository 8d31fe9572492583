"""The committed bundled URDFs: the manifest says which bytes were validated here, so a load of
one of them may skip yourdfpy's validation; any other file (an edited copy too) is validated."""

import shutil

import pytest

from pm_dhj.formats import bundled, loader
from pm_dhj.formats.files import read_urdf_tree
from pm_dhj.formats.urdf_tree import read_standard_part

FILES = sorted(bundled.MODELS_DIR.glob("*.urdf"))


def test_the_manifest_lists_every_committed_urdf_as_it_is():
    """Regenerate with ``cd models/urdf && sha256sum *.urdf > SHA256SUMS`` after a change."""
    hashes = bundled.committed_hashes(bundled.MANIFEST)
    assert sorted(hashes) == [p.name for p in FILES] and len(FILES) == 9
    assert all(bundled.is_committed(p) for p in FILES)


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_every_committed_urdf_passes_yourdfpys_validation_cleanly(path):
    _, warnings = read_standard_part(path, read_urdf_tree(path))
    assert warnings == []


def test_an_edited_or_moved_copy_is_validated(tmp_path, monkeypatch):
    folder = tmp_path / "urdf"
    folder.mkdir()
    shutil.copy(bundled.MANIFEST, folder / "SHA256SUMS")
    copy = folder / FILES[0].name
    shutil.copy(FILES[0], copy)
    assert bundled.is_committed(copy, folder)
    assert not bundled.is_committed(copy)  # not in the bundled folder
    copy.write_text(copy.read_text().replace("</robot>", "<!-- edited --></robot>"))
    assert not bundled.is_committed(copy, folder)
    seen = []
    monkeypatch.setattr(loader, "check_standard_part", lambda *a: seen.append(a) or [])
    loader.load_urdf(FILES[0])
    assert seen == []  # committed: not validated again
    loader.load_urdf(copy)
    assert len(seen) == 1
