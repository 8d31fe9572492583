"""The views stage by concept: colours, page, drawing, server; old paths and lazy names kept."""

import importlib
import subprocess
import sys

import pytest

import pm_dhj.viz

OLD_PATHS = {
    "pm_dhj.viz.viewer": ("colours", "page", "drawing", "server"),
    "pm_dhj.viz.scenes": ("colours", "drawing"),
    "pm_dhj.viz.meshcat_server": ("server",),
}


@pytest.mark.parametrize("old", sorted(OLD_PATHS))
def test_an_old_module_re_exports_the_new_modules_objects(old):
    module = importlib.import_module(old)
    homes = {f"pm_dhj.viz.{new}" for new in OLD_PATHS[old]}
    assert module.__all__
    for name in module.__all__:
        value = getattr(module, name)
        if name != "meshcat":  # the viewer module's `meshcat` is the library itself
            assert getattr(value, "__module__", None) in homes or any(
                getattr(importlib.import_module(h), name, None) is value for h in homes
            ), (old, name)


def test_every_name_of_the_package_resolves_to_its_modules_object():
    for name in pm_dhj.viz.__all__:
        value = getattr(pm_dhj.viz, name)
        assert value.__module__.startswith("pm_dhj.viz."), name
        assert getattr(importlib.import_module(value.__module__), name) is value
    assert set(pm_dhj.viz.__all__) <= set(dir(pm_dhj.viz))
    with pytest.raises(AttributeError):
        pm_dhj.viz.no_such_name  # noqa: B018


def test_the_server_module_alone_loads_neither_pinocchio_nor_matplotlib():
    """The live server's child runs ``python -m pm_dhj.viz.server``: the package's names are
    lazy, so it does not pay for the drawing (Pinocchio) or the colours (Matplotlib)."""
    code = (
        "import sys, pm_dhj.viz.server; "
        "print(sorted(m for m in ('pinocchio', 'matplotlib', 'pm_dhj.viz.drawing') "
        "if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_the_server_is_started_from_its_own_module():
    from pm_dhj.viz.server import LocalMeshcatServer, ViewerError

    server = LocalMeshcatServer(legend="")
    try:
        with pytest.raises(ViewerError, match="not started"):
            server.process  # noqa: B018
    finally:
        server.close()  # removes its page
