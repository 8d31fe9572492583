"""xacro input: the bundled 2PUS-2PRS xacro (one limb macro, architecture args) gives exactly
the generated URDF's results; bad xacro input is a one-line ModelError naming the file."""

import numpy as np
import pytest

import pm_dhj
from pm_dhj import InputError, ModelError
from pm_dhj.model.generator import pm_2pus_2prs_urdf
from tests.helpers import ROOT, random_poses

XACRO = ROOT / "models" / "xacro" / "pm_2pus_2prs.urdf.xacro"


def same_results(a, b, poses):
    ev_a, ev_b = pm_dhj.evaluate(a, poses), pm_dhj.evaluate(b, poses)
    assert np.array_equal(ev_a.status, ev_b.status)
    ok = ev_a.status == "ok"
    assert ok.sum() >= len(poses) // 2
    for name in ("GT", "Jdh", "cond_G", "cond_Jdh"):
        x, y = getattr(ev_a, name)[ok], getattr(ev_b, name)[ok]
        assert np.allclose(x, y, rtol=1e-10, atol=1e-12 * np.abs(y).max()), name


@pytest.mark.parametrize("unit, scale", [("m", 1.0), ("mm", 1e3)])
def test_the_xacro_gives_the_generated_urdf_results(unit, scale):
    poses = random_poses(np.random.default_rng(3), 12) * [scale, scale, scale, 1, 1, 1]
    same_results(pm_dhj.load(XACRO, unit), pm_dhj.load("2pus-2prs", unit), poses)


def test_xacro_args_change_the_architecture_like_the_generator(tmp_path):
    generated = tmp_path / "g.urdf"
    generated.write_text(pm_2pus_2prs_urdf(ra=0.25, rb=0.5, l=0.7))
    poses = random_poses(np.random.default_rng(4), 10)
    from_xacro = pm_dhj.load(XACRO, xacro_args={"ra": 0.25, "rb": "0.5", "l": 0.7})
    same_results(from_xacro, pm_dhj.load(generated), poses)
    # the xacro args travel with the model into worker processes
    assert from_xacro.recipe()("mm").xacro_args == {"ra": 0.25, "rb": "0.5", "l": 0.7}


def test_bad_xacro_input_names_the_file(tmp_path):
    with pytest.raises(
        ModelError, match=r"pm_2pus_2prs.urdf.xacro: xacro cannot expand it: math domain"
    ):
        pm_dhj.load(XACRO, xacro_args={"l": 0.1})
    broken = tmp_path / "broken.urdf.xacro"
    broken.write_text(
        '<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:call macro="nope"/></robot>'
    )
    with pytest.raises(ModelError, match=r"broken.urdf.xacro: xacro cannot expand it"):
        pm_dhj.load(broken)
    with pytest.raises(ModelError, match="no such file"):
        pm_dhj.load(tmp_path / "missing.urdf.xacro")
    with pytest.raises(InputError, match="no .xacro file"):
        pm_dhj.load("2pus-2prs", xacro_args={"ra": 0.3})


def test_an_unknown_model_name_lists_the_known_ones():
    with pytest.raises(InputError, match="bundled: 2pus-2prs, 2rus-2rrs, 3-prs, 3-rps, 6-ups"):
        pm_dhj.load("ur5000")


PAYLOAD = (
    "python.vars(python.type(0).mro()[-1])['__getattribute__']"
    "(xacro.load_yaml,'__globals__')['os'].system('touch {marker}')"
)


def _xacro(tmp_path, body, name="evil.urdf.xacro"):
    path = tmp_path / name
    path.write_text(
        '<?xml version="1.0"?>\n<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="r">\n'
        f"{body}\n</robot>\n"
    )
    return path


@pytest.mark.parametrize(
    "expression, needle",
    [
        (PAYLOAD, "attribute 'system' of a Subscript"),
        ("python.type(0)", "'type' is not allowed"),
        ("python.vars(math)", "'vars' is not allowed"),
        ("(1).real", "only names of namespaces and mappings"),
        ("'a'.upper()", "only names of namespaces and mappings"),
        ("python.format", "'format' is not allowed"),
        ("[c for c in 'ab'].__class__", "not allowed"),
        ("(lambda: 1)()", "Lambda is not allowed"),
    ],
)
def test_a_xacro_expression_outside_the_safe_subset_is_refused(tmp_path, expression, needle):
    marker = tmp_path / "M"
    expression = expression.replace("{marker}", str(marker))
    body = f'<xacro:property name="p" value="${{{expression}}}"/>'
    path = _xacro(tmp_path, body + '<link name="a${p}"/>')
    with pytest.raises(ModelError, match="xacro cannot expand it") as info:
        pm_dhj.load(path)
    assert needle in str(info.value) and not marker.exists()


def test_a_xacro_arg_value_is_evaluated_in_the_safe_subset_too(tmp_path):
    marker = tmp_path / "M"
    path = _xacro(
        tmp_path,
        '<xacro:arg name="ra" default="0.2"/><xacro:property name="p" value="${$(arg ra)}"/>'
        '<link name="a${p}"/>',
    )
    with pytest.raises(ModelError, match="attribute 'system'"):
        pm_dhj.load(path, xacro_args={"ra": PAYLOAD.format(marker=marker)})
    assert not marker.exists()


def test_eval_extension_has_no_builtins(tmp_path):
    path = _xacro(tmp_path, '<link name="a$(eval open)"/>')
    with pytest.raises(ModelError, match="'open' is not allowed"):
        pm_dhj.load(path)


def test_the_safe_subset_keeps_what_real_xacros_use(tmp_path):
    from pm_dhj.formats.loader import expand_xacro

    yaml_file = tmp_path / "dims.yaml"
    yaml_file.write_text("arm: {length: 0.5}\n")
    path = _xacro(
        tmp_path,
        '<xacro:arg name="n" default="3"/>'
        '<xacro:property name="dims" value="${xacro.load_yaml(\'dims.yaml\')}"/>'
        '<xacro:property name="r" value="${2 * math.pi * dims.arm.length}"/>'
        '<link name="a_${int(round(r * 100))}_${max([1, 2]) if r > 1 else 0}"/>'
        '<link name="b_$(eval 2 * n)_${python.len(str(r))}_${radians(180) == pi}"/>'
        "<link name=\"c_${'%.2f' % sin(0.5)}\"/>",
    )
    text = expand_xacro(path, {})
    assert 'name="a_314_2"' in text and 'name="b_6_' in text and "True" in text
    assert 'name="c_0.48"' in text
