"""A model page embeds its meshes: only meshes under the model's folder (or named by
``package://``) are kept, so a URDF cannot pull another file's bytes into a page."""

from pm_dhj.model import BUNDLED_MODEL, load

STL = """solid tiny
facet normal 0 0 1
outer loop
vertex 0 0 0
vertex 0.1 0 0
vertex 0 0.1 0
endloop
endfacet
endsolid tiny
"""


def _model_with_meshes(tmp_path):
    (tmp_path / "secret").mkdir()
    (tmp_path / "model").mkdir()
    (tmp_path / "secret" / "s.stl").write_text(STL)
    (tmp_path / "model" / "ok.stl").write_text(STL)
    text = BUNDLED_MODEL.read_text()
    box = '<box size="0.04 0.04 0.03"/>'
    assert text.count(box) >= 2
    text = text.replace(box, f'<mesh filename="file://{tmp_path}/secret/s.stl"/>', 1)
    text = text.replace(box, f'<mesh filename="file://{tmp_path}/model/ok.stl"/>', 1)
    path = tmp_path / "model" / "m.urdf"
    path.write_text(text)
    return path


def test_a_mesh_outside_the_models_folder_is_left_out_with_a_warning(tmp_path):
    clm = load(_model_with_meshes(tmp_path))
    meshes = [o.meshPath for o in clm.visual_model.geometryObjects if o.meshPath.endswith(".stl")]
    assert meshes == [str(tmp_path / "model" / "ok.stl")]
    assert any("secret/s.stl is outside the model's folder" in w for w in clm.warnings)
