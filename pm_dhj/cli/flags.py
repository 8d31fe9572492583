"""CLI, the one place where API parameters become flags (library errors name parameters).

A library error spells the parameter as in a call, ``out='x': ...``, and says which in
:attr:`pm_dhj.core.errors.InputError.param`; the CLI shows ``--out 'x': ...`` instead.
"""

import re

FLAGS = {
    "actuated": "--q",
    "address": "--dask",
    "axes": "--joint",
    "bounds": "--param",
    "chunk_size": "--chunk-size",
    "budget": "--budget",
    "cond_range": "--cond-range",
    "design": "--set",
    "engine": "--engine",
    "format": "--format",
    "h": "--h",
    "html": "--html",
    "kind": "--engine",
    "l": "--l",
    "min_feasible": "--min-reach",
    "model": "--model",
    "near": "--near",
    "objective": "--objective",
    "objectives": "--objectives",
    "out": "--out",
    "output": "-o",
    "points": "--point",
    "pose": "--pose",
    "q": "--q",
    "resume": "--resume",
    "ra": "--ra",
    "rb": "--rb",
    "resolution": "--resolution",
    "seed": "--seed",
    "selection": "--selection",
    "starts": "--starts",
    "task": "--task",
    "tolerance": "--tolerance",
    "wrt": "--gradient",
    "xacro_args": "--xacro-arg",
}
"""API parameter -> the flag that sets it."""


def flag_message(exc: Exception) -> str:
    """The text of ``exc`` with each of its API parameters (``exc.param``) written as the flag
    that sets it: ``name=VALUE`` becomes ``--flag VALUE`` and a bare ``name=`` the flag."""
    text = str(exc)
    names = getattr(exc, "param", None)
    for name in (names,) if isinstance(names, str) else names or ():
        flag = FLAGS.get(name)
        if flag is None:
            continue
        text = re.sub(rf"(?<![\w.-]){re.escape(name)}=(?=[^\s:,)])", f"{flag} ", text)
        text = re.sub(rf"(?<![\w.-]){re.escape(name)}=", flag, text)
    return text
