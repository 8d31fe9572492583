"""Model stage, xacro expressions: ``${...}`` and ``$(eval ...)`` in a safe subset of Python.

xacro's own evaluator is replaced while pm_dhj expands a file.

A xacro is code: xacro evaluates its expressions with Python's ``eval`` and only refuses names
with a double underscore, so ``${python.vars(python.type(0).mro()[-1])[...]}`` reaches ``os``
and ``$(eval ...)`` has all of Python's builtins. pm_dhj expands every xacro (a model file, a
``--xacro-arg`` value substituted into ``${$(arg ra)}``, a design study's parameters) with
the subset below; anything else is refused with xacro's error naming the expression.

The safe subset:

* literals, tuples, lists, dicts, sets, arithmetic, comparisons, ``and``/``or``/``not``,
  ``a if c else b``, subscripts and slices, comprehensions, f-strings;
* names that do not start with ``_`` and are not introspection or I/O builtins
  (:data:`DENIED_NAMES`: ``type``, ``vars``, ``getattr``, ``open``, ``eval``, ...);
* attribute access ``a.b.c`` only from a name bound to a namespace or a mapping (xacro's
  ``math``, ``python``, ``xacro`` and property namespaces, YAML dictionaries from
  ``xacro.load_yaml``), never on a call's result, a literal or any other object, and never to
  an attribute that starts with ``_`` or is denied;
* calls of what those names and attributes reach; no ``lambda``, no assignment expressions.
"""

from __future__ import annotations

import ast
import contextlib
import errno
import os
import stat
import threading
from typing import TYPE_CHECKING, Any, Iterator, Mapping, Optional, Union

import xacro
from xacro import substitution_args

if TYPE_CHECKING:  # annotations only
    from types import CodeType

    from xacro import Table


DENIED_NAMES = frozenset(
    {
        "type",
        "vars",
        "dir",
        "getattr",
        "setattr",
        "delattr",
        "hasattr",
        "eval",
        "exec",
        "compile",
        "open",
        "input",
        "globals",
        "locals",
        "breakpoint",
        "help",
        "object",
        "super",
        "memoryview",
        "classmethod",
        "staticmethod",
        "property",
        "mro",
        "format",
        "format_map",
    }
)
"""Names and attributes no xacro expression may use."""

_NODES = (
    ast.Expression,
    ast.Constant,
    ast.Name,
    ast.Load,
    ast.Store,
    ast.BinOp,
    ast.UnaryOp,
    ast.BoolOp,
    ast.Compare,
    ast.IfExp,
    ast.Call,
    ast.keyword,
    ast.Subscript,
    ast.Slice,
    ast.Tuple,
    ast.List,
    ast.Dict,
    ast.Set,
    ast.Attribute,
    ast.ListComp,
    ast.SetComp,
    ast.DictComp,
    ast.GeneratorExp,
    ast.comprehension,
    ast.JoinedStr,
    ast.FormattedValue,
    ast.operator,
    ast.unaryop,
    ast.boolop,
    ast.cmpop,
)


class UnsafeExpression(ValueError):
    """A xacro expression outside the safe subset (xacro reports it with the expression)."""


def check_expression(text: str, namespace: Union[dict[str, object], Table]) -> CodeType:
    """Parse ``text`` and refuse it unless it is in the safe subset (module docstring);
    ``namespace`` resolves the roots of attribute chains. Returns the compiled code."""
    try:
        tree = ast.parse(str(text).strip(), mode="eval")
    except SyntaxError as exc:
        raise UnsafeExpression(f"not an expression ({exc.msg})") from None
    for node in ast.walk(tree):
        if not isinstance(node, _NODES):
            raise UnsafeExpression(f"{type(node).__name__} is not allowed in a xacro expression")
        if isinstance(node, ast.Name):
            _check_name(node.id)
        elif isinstance(node, ast.Attribute):
            _check_attribute(node, namespace)
    return compile(tree, "<xacro expression>", "eval")


def _check_name(name):
    if name.startswith("_") or name in DENIED_NAMES:
        raise UnsafeExpression(f"the name {name!r} is not allowed in a xacro expression")


def _check_attribute(node, namespace):
    _check_name(node.attr)
    root = node.value
    while isinstance(root, ast.Attribute):
        root = root.value
    if not isinstance(root, ast.Name):
        raise UnsafeExpression(
            f"attribute {node.attr!r} of a {type(root).__name__}: only names of namespaces and "
            "mappings have attributes in a xacro expression"
        )
    try:
        value = namespace[root.id]
    except Exception:  # an undefined name: eval reports it as xacro does
        value = None
    if not isinstance(value, dict):
        raise UnsafeExpression(
            f"attribute {node.attr!r} of {root.id!r}: only namespaces and mappings have "
            "attributes in a xacro expression"
        )


def safe_eval(expr: str, globals: Table, locals: Optional[Mapping[str, object]] = None) -> object:
    """Drop-in for ``xacro.safe_eval``: the safe subset, no builtins."""
    code = check_expression(expr, globals if locals is None else _Chain(locals, globals))
    globals.update(__builtins__={})
    return eval(code, globals, locals)


class _Chain:
    """Look names up in ``first``, then ``second`` (eval's locals, then globals)."""

    def __init__(self, first: Any, second: Any) -> None:
        self.first, self.second = first, second

    def __getitem__(self, key):
        try:
            return self.first[key]
        except KeyError:
            return self.second[key]


def _substitution_eval(functions_of):
    """Drop-in for ``xacro.substitution_args._eval`` (``$(eval ...)``): the safe subset over
    the functions and args xacro offers there, no builtins."""

    def evaluate(text, context):
        names = functions_of(context)
        return str(eval(check_expression(text, names), {"__builtins__": {}}, names))

    return evaluate


_LOCK = threading.Lock()


def _regular_open(file: Any, mode: str = "r", *args: Any, **kwargs: Any) -> Any:
    """``open`` for xacro's own reads (``<xacro:include>``, ``xacro.load_yaml``): only a
    regular file is opened; a FIFO, a socket or a device (whose read would block for ever) is
    an OSError that xacro reports with the file's name."""
    if "r" in mode and not any(c in mode for c in "wax+"):
        flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
        fd = os.open(file, flags)
        try:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise OSError(
                    errno.EINVAL, "not a regular file (a FIFO, a socket or a device)", str(file)
                )
        finally:
            os.close(fd)
    return open(file, mode, *args, **kwargs)


@contextlib.contextmanager
def restricted_xacro() -> Iterator[None]:
    """While the block runs, xacro evaluates ``${...}`` and ``$(eval ...)`` in the safe subset,
    and opens (includes, ``load_yaml``) only regular files: a FIFO there is refused, not read.

    xacro is a module of globals, so its evaluators are swapped for the block's duration
    (under a lock: one expansion at a time in a process) and restored after it.
    """

    def functions_of(context):
        args = context.setdefault("arg", {})
        names = {k: substitution_args.convert_value(v, "auto") for k, v in args.items()}
        names.update({k: v for k, v in substitution_args._eval_dict.items() if k[0] != "_"})
        names.update(list=list, dict=dict, map=map, str=str, float=float, int=int)
        names.update(
            arg=lambda name: substitution_args.convert_value(
                substitution_args._eval_arg(name, args=args), "auto"
            ),
            dirname=lambda: substitution_args._eval_dirname(context["filename"]),
        )
        return names

    with _LOCK:
        saved = xacro.safe_eval, substitution_args._eval
        xacro.safe_eval = safe_eval
        substitution_args._eval = _substitution_eval(functions_of)
        # xacro's module-level `open` (includes, load_yaml) refuses FIFOs and devices
        xacro.open = _regular_open
        try:
            yield
        finally:
            xacro.safe_eval, substitution_args._eval = saved
            del xacro.open
