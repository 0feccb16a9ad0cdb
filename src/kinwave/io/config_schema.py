"""Typed schemas of stage configs: a dataclass per config, checked against the resolved plain dict.

A schema is a dataclass whose fields are the config's keys and whose annotations are their types;
:func:`validate` walks them (``typing.get_type_hints``) beside the config:

- ``int`` (not a bool, nor a float such as 2.0), ``float`` (an int is accepted; finite unless the
  field allows otherwise), ``bool`` (true or false only), ``str``, ``None`` (null);
- ``T | None``, other unions of these, ``Literal["a", "b"]``;
- ``list[T]``, ``tuple[T, U, V]`` / ``tuple[T, ...]`` (a YAML list of that length), ``dict[K, V]``;
- a nested dataclass (a mapping with exactly its keys), ``Any`` (free-form: anything goes).

Ranges ride on a field's metadata, made by :func:`positive`, :func:`at_least`, :func:`in_range`,
:func:`non_empty` (or :func:`constraint`, of which they are short forms). A range applies to every
number the field holds (each item of a ``list[float]``), ``non_empty`` to every string and list.
A field may be left out of the config only if it is made ``omittable`` (a keyword of each helper).
What ties one key to another (a time that must be one of a list, a bound below another) is the
dataclass's own static method ``relations(value, key)``, called once its fields have passed; it
raises :func:`relation_error`.

Every failure raises :class:`kinwave.io.config_check.ConfigError` in that module's words, naming the
full dotted key (``rows[3].source``), the value and what is allowed; a key of the config that the
schema lacks and a field of the schema that the config lacks are failures too. :func:`validate`
only reads: it neither converts nor returns the config, so what a stage sees is what it saw before.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
from collections.abc import Mapping
from typing import Any, Literal, Union, get_args, get_origin, get_type_hints

from kinwave.io.config_check import SEED_MAX, ConfigError, bound

_NO_RANGE: dict[str, Any] = {"lo": None, "hi": None, "lo_open": False, "hi_open": False,
                             "finite": True, "non_empty": False}


def _error(message: str, key: str) -> ConfigError:
    """A ConfigError that keeps the key it names (for unions: which arm failed where)."""
    exc = ConfigError(message)
    exc.key = key  # type: ignore[attr-defined]
    return exc


def relation_error(key: str, value: Any, must: str) -> ConfigError:
    """The ConfigError of a ``relations`` check: ``config key 'late.t' = 0.3: must be one of ...``."""
    return _error(f"{_name(key)} = {value!r}: must be {must}", key)


def constraint(*, lo: float | None = None, hi: float | None = None, lo_open: bool = False,
               hi_open: bool = False, finite: bool = True, non_empty: bool = False,
               omittable: bool = False) -> Any:
    """A dataclass field whose numbers lie in ``[lo, hi]`` (``*_open``: the bound excluded), finite
    unless ``finite=False``; ``non_empty``: no empty string or list in it; ``omittable``: the config
    may leave the key out (the field's default, None, is never used: nothing is filled in)."""
    meta = {"lo": lo, "hi": hi, "lo_open": lo_open, "hi_open": hi_open, "finite": finite,
            "non_empty": non_empty, "omittable": omittable}
    return dataclasses.field(default=None, metadata=meta) if omittable else dataclasses.field(metadata=meta)


def positive(*, omittable: bool = False) -> Any:
    """Numbers > 0 (a time step, a length, a count of runs)."""
    return constraint(lo=0, lo_open=True, omittable=omittable)


def at_least(lo: float, *, omittable: bool = False) -> Any:
    """Numbers >= ``lo`` (a density: at_least(0); a count: at_least(1))."""
    return constraint(lo=lo, omittable=omittable)


def in_range(lo: float, hi: float, *, lo_open: bool = False, hi_open: bool = False, omittable: bool = False) -> Any:
    """Numbers in [lo, hi] (``*_open``: that bound excluded)."""
    return constraint(lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, omittable=omittable)


def seed_range(*, omittable: bool = False) -> Any:
    """A seed: an integer in [0, SEED_MAX] (what an HDF5 attribute of the provenance holds)."""
    return constraint(lo=0, hi=SEED_MAX, omittable=omittable)


def non_empty(*, omittable: bool = False) -> Any:
    """No empty string or list (a path, a name, a grid)."""
    return constraint(non_empty=True, omittable=omittable)


def omittable() -> Any:
    """A key the config may leave out, of any value its type allows."""
    return constraint(omittable=True)


def validate(conf: Mapping[str, Any], schema: type, *, where: str = "") -> None:
    """ConfigError unless ``conf`` (a resolved plain config, or its node ``where``) is exactly what
    the dataclass ``schema`` describes."""
    if not (isinstance(schema, type) and dataclasses.is_dataclass(schema)):
        raise TypeError(f"schema {schema!r} is not a dataclass type")
    _check(conf, schema, where, _NO_RANGE)


# --------------------------------------------------------------------------- messages

def _name(key: str) -> str:
    return f"config key '{key}'" if key else "the config"


def _shown(value: Any) -> str:
    text = repr(value)
    return f"{text if len(text) <= 80 else text[:77] + '...'} ({type(value).__name__})"


def _interval(meta: Mapping[str, Any]) -> str:
    lo, hi = meta["lo"], meta["hi"]
    if lo is None and hi is None:
        return ""
    left = "(" if meta["lo_open"] or lo is None else "["
    right = ")" if meta["hi_open"] or hi is None else "]"
    return f" in {left}{'-inf' if lo is None else bound(lo)}, {'inf' if hi is None else bound(hi)}{right}"


def describe(tp: Any, meta: Mapping[str, Any] = _NO_RANGE) -> str:
    """What a value of type ``tp`` (and ``meta``'s range) may be, in words."""
    origin, args = get_origin(tp), get_args(tp)
    if tp is Any:
        return "anything"
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return f"a mapping of {', '.join(f.name for f in dataclasses.fields(tp))}"
    if origin in (Union, types.UnionType):
        return " or ".join(describe(a, meta) for a in args)
    if origin is Literal:
        return f"one of {', '.join(map(str, args))}"
    if origin is list:
        return f"a{' non-empty' if meta['non_empty'] else ''} list, each item {describe(args[0], meta)}"
    if origin is tuple:
        n = "any number of" if len(args) == 2 and args[1] is Ellipsis else str(len(args))
        return f"a list of {n} items"
    if origin is dict:
        return f"a mapping, each value {describe(args[1], meta)}"
    if tp is type(None) or tp is None:
        return "null"
    if tp is bool:
        return "true or false"
    if tp is int:
        return f"an integer{_interval(meta)}"
    if tp is float:
        return f"a {'finite ' if meta['finite'] else ''}number{_interval(meta)}"
    if tp is str:
        return "a non-empty string" if meta["non_empty"] else "a string"
    raise TypeError(f"config schemas do not support the type {tp!r}")


def _fail(key: str, value: Any, tp: Any, meta: Mapping[str, Any], *, typed: bool = False) -> ConfigError:
    allowed = describe(tp, meta)
    shown = repr(value) if typed else _shown(value)
    return _error(f"{_name(key)} = {shown}: must be {allowed}", key)


# --------------------------------------------------------------------------- the walk

def _in_range(x: float, meta: Mapping[str, Any]) -> bool:
    lo, hi = meta["lo"], meta["hi"]
    return not ((lo is not None and (x < lo or (meta["lo_open"] and x == lo)))
                or (hi is not None and (x > hi or (meta["hi_open"] and x == hi))))


def _child(key: str, part: Any) -> str:
    return f"{key}.{part}" if key else str(part)


def _check(value: Any, tp: Any, key: str, meta: Mapping[str, Any]) -> None:
    origin, args = get_origin(tp), get_args(tp)
    if tp is Any:
        return
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        _check_fields(value, tp, key)
    elif origin in (Union, types.UnionType):
        _check_union(value, tp, args, key, meta)
    elif origin is Literal:
        if not any(type(value) is type(a) and value == a for a in args):
            raise _fail(key, value, tp, meta)
    elif origin in (list, tuple):
        _check_sequence(value, tp, args, key, meta)
    elif origin is dict:
        if not isinstance(value, Mapping):
            raise _fail(key, value, tp, meta)
        for k, v in value.items():
            _check(k, args[0], f"{key}[{k!r}]", _NO_RANGE)
            _check(v, args[1], _child(key, k), meta)
    elif tp is type(None) or tp is None:
        if value is not None:
            raise _fail(key, value, tp, meta)
    elif tp in (bool, str):
        if not isinstance(value, tp):
            raise _fail(key, value, tp, meta)
        if tp is str and meta["non_empty"] and not value.strip():
            raise _fail(key, value, tp, meta, typed=True)
    elif tp in (int, float):
        allowed_types = (int,) if tp is int else (int, float)
        if isinstance(value, bool) or not isinstance(value, allowed_types):
            raise _fail(key, value, tp, meta)
        if (tp is float and meta["finite"] and not math.isfinite(value)) or \
                (not math.isnan(value) and not _in_range(value, meta)):
            raise _fail(key, value, tp, meta, typed=True)
    else:
        raise TypeError(f"config schemas do not support the type {tp!r} (key '{key}')")


@functools.cache
def _hints(schema: type) -> dict[str, Any]:
    return get_type_hints(schema)


def _check_fields(value: Any, schema: type, key: str) -> None:
    fields = dataclasses.fields(schema)
    if not isinstance(value, Mapping):
        raise _fail(key, value, schema, _NO_RANGE)
    names = [f.name for f in fields]
    for k in value:
        if k not in names:
            whose = "its parameters" if not key else f"the parameters under '{key}'"
            raise _error(f"{_name(_child(key, k))} is not a parameter of this stage; {whose}: "
                         f"{', '.join(names)}", _child(key, k))
    hints = _hints(schema)
    for f in fields:
        meta = {**_NO_RANGE, **f.metadata}
        if f.name not in value:
            if meta.get("omittable"):
                continue
            raise _error(f"{_name(_child(key, f.name))} is missing (must be {describe(hints[f.name], meta)})",
                         _child(key, f.name))
        _check(value[f.name], hints[f.name], _child(key, f.name), meta)
    relations = getattr(schema, "relations", None)
    if relations is not None:
        relations(value, key)


def _check_union(value: Any, tp: Any, args: tuple[Any, ...], key: str, meta: Mapping[str, Any]) -> None:
    errors: list[ConfigError] = []
    for arm in args:
        try:
            _check(value, arm, key, meta)
            return
        except ConfigError as exc:
            errors.append(exc)
    # the value had the shape of an arm and an item of it failed: that item's message says more
    nested = [e for e in errors if getattr(e, "key", key) != key]
    if nested:
        raise nested[0]
    raise _fail(key, value, tp, meta)


def _check_sequence(value: Any, tp: Any, args: tuple[Any, ...], key: str, meta: Mapping[str, Any]) -> None:
    if not isinstance(value, (list, tuple)):
        raise _fail(key, value, tp, meta)
    if meta["non_empty"] and not value:
        raise _fail(key, value, tp, meta, typed=True)
    if get_origin(tp) is list or (len(args) == 2 and args[1] is Ellipsis):
        items = [(v, args[0]) for v in value]
    else:
        if len(value) != len(args):
            raise _fail(key, value, tp, meta, typed=True)
        items = list(zip(value, args))
    for i, (v, arm) in enumerate(items):
        _check(v, arm, f"{key}[{i}]", meta)
