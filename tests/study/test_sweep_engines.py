"""What sweep() evaluates: the caller's engine object as it is, and a model file as it is now
(the cache of engines is keyed on the file's content)."""

import shutil

import numpy as np

import pm_dhj
from pm_dhj.model import BUNDLED_MODEL
from tests.helpers import swap

GRID = {"y": [0.02], "z": [0.15], "rx": [0.1, 0.2], "ry": [-0.2, 0.1]}


def test_sweep_uses_the_callers_engine_object_as_it_is():
    clm = pm_dhj.load(BUNDLED_MODEL)
    before = pm_dhj.sweep(clm, GRID, units="m", progress=False)
    other = "y@(1,3); z@1; z@2; z@4"
    object.__setattr__(clm, "default_selection", other)
    after = pm_dhj.sweep(clm, GRID, units="m", progress=False)
    assert before.selection != other and after.selection == other
    assert not np.allclose(before.data["m"]["cond_Jdh"], after.data["m"]["cond_Jdh"])


def test_an_edited_model_file_is_loaded_again(tmp_path):
    path = tmp_path / "m.urdf"
    shutil.copy(BUNDLED_MODEL, path)
    first = pm_dhj.sweep(path, GRID, units="m", progress=False).data["m"]["cond_Jdh"]
    text = path.read_text()
    path.write_text(swap(text, r'selection="[^"]*"', 'selection="y@(1,3); z@1; z@2; z@4"'))
    second = pm_dhj.sweep(path, GRID, units="m", progress=False).data["m"]["cond_Jdh"]
    assert np.all(np.isfinite(first)) and not np.allclose(first, second)
