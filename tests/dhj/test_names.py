"""One vocabulary: a batch result and a single-pose result name the same things alike, and
statuses are string enums that serialise as the words they always were."""

import dataclasses
import json

import numpy as np

import pm_dhj
from pm_dhj.core.statuses import Singularity, Status
from pm_dhj.dhj.evaluate import Evaluation, PoseJacobians

PER_POSE_ONLY = {
    "pose", "q", "points", "singular", "problem", "form", "Jdh_inverse", "selection",
    "assembly_mode",  # the forward closure's mode of one query (issue 29, item 14)
}


def test_batch_and_single_results_share_their_names():
    engine = pm_dhj.Pm2PUS2PRS()
    poses = np.array([[0, 0.0, 0.15, 0.1, -0.2, 0], [0, 0.01, 0.16, -0.1, 0.3, 0]])
    ev = pm_dhj.evaluate(engine, poses)
    batch = {f.name for f in dataclasses.fields(Evaluation)} | {"lti", "singularity"}
    single = ev.at(1)
    for field in dataclasses.fields(PoseJacobians):
        if field.name in PER_POSE_ONLY or field.name in ("iti", "oti", "transmission_problem"):
            continue
        assert field.name in batch, field.name
        mine, theirs = getattr(single, field.name), getattr(ev, field.name)[1]
        if field.name in ("status", "singularity"):
            assert mine == theirs
        else:
            np.testing.assert_allclose(np.asarray(mine, float), np.asarray(theirs, float))
    assert single.status == ev.status[1] and single.singularity == ev.singularity[1]
    np.testing.assert_array_equal(ev.lci, ev.lci_Jdh)  # the old names still answer


def test_statuses_are_str_enums_that_serialise_as_before():
    assert Status.OK == "ok" and f"{Status.CONSTRAINT_SINGULAR}" == "constraint-singular"
    assert json.dumps({"status": Status.INVALID_SELECTION}) == '{"status": "invalid-selection"}'
    assert [str(c) for c in Singularity] == ["none", "inverse", "direct", "constraint"]
    result = pm_dhj.query(pm_dhj.Pm2PUS2PRS(), pose={"y": 0.01, "z": 0.15, "rx": 0.1})
    assert isinstance(result.status, Status) and result.status is Status.OK
    assert isinstance(result.singularity, Singularity)
    record = json.loads(json.dumps({"status": result.status, "singularity": result.singularity}))
    assert record == {"status": "ok", "singularity": "none"}
