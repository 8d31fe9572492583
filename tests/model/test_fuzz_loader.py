"""Fuzz the loader with mutated copies of every bundled URDF: a model loads and evaluates at
its home with a known status and finite numbers, or fails with a typed error.

One fuzzer serves both this test (hypothesis draws the mechanism and the mutation's seed) and
the adversarial suite's long runs (``python -m tests.adversarial.suite --fuzz N``).
"""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lxml import etree

from pm_dhj.formats.robots import closed_loop_path
from pm_dhj.model import MECHANISMS, MODELS_DIR
from tests.adversarial.suite import mutate, run_fuzz

TREES = {name: etree.parse(str(m.urdf)) for name, m in MECHANISMS.items()}
FOREIGN = {
    "cassie.sdf": etree.parse(str(closed_loop_path("erd:cassie"))),
    "2pus-2prs.xml": etree.parse(str(MODELS_DIR.parent / "mjcf" / "pm_2pus_2prs.xml")),
}


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(TREES)), st.integers(0, 2**32 - 1))
def test_mutated_models_load_or_raise_a_typed_error(tmp_path_factory, name, seed):
    path = tmp_path_factory.mktemp("fuzz") / "m.urdf"
    path.write_text(mutate(np.random.default_rng(seed), TREES[name]))
    assert run_fuzz(path) is None, path.read_text()[:300]


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(FOREIGN)), st.integers(0, 2**32 - 1))
def test_mutated_sdf_and_mjcf_load_or_raise_a_typed_error(tmp_path_factory, name, seed):
    path = tmp_path_factory.mktemp("fuzz") / name
    path.write_text(mutate(np.random.default_rng(seed), FOREIGN[name]))
    assert run_fuzz(path) is None, path.read_text()[:300]
