"""Fuzz the loader with mutated copies of the bundled URDF: every failure is a typed error."""

import copy

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lxml import etree

from pm_dhj import evaluate
from pm_dhj.dhj.evaluate import STATUSES
from pm_dhj.errors import PmDhjError
from pm_dhj.model import BUNDLED_MODEL, load

TREE = etree.parse(str(BUNDLED_MODEL))
ELEMENTS = list(TREE.getroot().iter(etree.Element))
VALUES = [
    "",
    "abc",
    "nan",
    "inf",
    "-1",
    "0",
    "1e308",
    "0 0",
    "1 2 3",
    "1 2 3 4",
    "rod_1",
    "platform",
    "slider_2",
    "floating",
    "fixed",
    "continuous",
    "spherical",
    "rigid",
    "TyTzRxRy",
    "TzRxRy",
    "Tq",
    "x@1",
    "0.0 0.0 1.0",
    "-0.5 0.2 9",
    "base",
]


@st.composite
def mutated_urdf(draw):
    tree = copy.deepcopy(TREE)
    elements = list(tree.getroot().iter(etree.Element))
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["delete", "attribute", "duplicate", "truncate"]))
        element = draw(st.sampled_from(elements[1:]))
        if kind == "delete" and element.getparent() is not None:
            element.getparent().remove(element)
        elif kind == "attribute" and element.attrib:
            name = draw(st.sampled_from(sorted(element.attrib)))
            element.set(name, draw(st.sampled_from(VALUES)))
        elif kind == "duplicate" and element.getparent() is not None:
            element.getparent().append(copy.deepcopy(element))
        elif kind == "truncate":
            text = etree.tostring(tree).decode()
            return text[: draw(st.integers(0, len(text)))]
    return etree.tostring(tree).decode()


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_urdf())
def test_mutated_urdf_loads_or_raises_a_typed_error(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("fuzz") / "m.urdf"
    path.write_text(text)
    try:
        clm = load(path)
        if clm.platform is not None:
            ev = evaluate(clm, clm.home_pose[None])
    except PmDhjError as exc:
        assert str(exc)
    else:
        # a model that loads evaluates at its home: a known status, finite numbers where ok
        if clm.platform is not None:
            assert ev.status[0] in STATUSES, ev.status[0]
            assert ev.status[0] != "ok" or np.all(np.isfinite(ev.Jdh[0])), ev.problems[0]
