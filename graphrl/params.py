"""Parameters as frozen dataclasses: one definition per parameter, checked in one place.

Every tunable object of the library (a task, an agent, a controller, a budget) takes a
frozen dataclass of its parameters. The dataclass is also the Hydra schema (the app layer
registers it), so a key is defined once; its value and the reason for it live in a YAML
preset under `graphrl/conf/`. A dataclass checks its own ranges in `__post_init__` with the
helpers below, and `build` turns a plain mapping into it, naming the full key of any
unknown, missing or out-of-range value (`agent.schedule.t_min.start=-1 ...`).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import types
import typing
from collections.abc import Mapping, Sequence
from typing import Any, TypeVar

T = TypeVar("T")


class ConfigError(ValueError):
    """A user-facing configuration mistake: reported in one line, exit code 2.

    `key` is the dotted path of the offending value relative to where it was raised;
    `build` prefixes the path of every enclosing object, so the message names the full key.
    """

    def __init__(self, key: str, message: str | None = None) -> None:
        if message is None:  # ConfigError("a whole message"), with no key to prefix
            key, message = "", key
        self.key, self.message = key, message
        # "key=value is ..." for one value; "key: ..." for a check across an object's fields
        if not key:
            text = message
        elif message.startswith(("=", " ")):
            text = f"{key}{message}"
        else:
            text = f"{key}: {message}"
        super().__init__(text)

    def within(self, prefix: str) -> ConfigError:
        if not prefix:
            return self
        key = f"{prefix}.{self.key}" if self.key and not self.key.startswith("[") else (
            f"{prefix}{self.key}")
        return ConfigError(key, self.message)


def fail(key: str, value: Any, allowed: str) -> typing.NoReturn:
    raise ConfigError(key, f"={_show(value)} is out of range: must be {allowed}")


def _show(value: Any) -> str:
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    return f"{value!r}" if isinstance(value, str) else f"{value}"


def positive(obj: Any, *keys: str, allow_zero: bool = False) -> None:
    """Each named field is finite and > 0 (or >= 0)."""
    for key in keys:
        v = getattr(obj, key)
        if not (math.isfinite(v) and (v >= 0 if allow_zero else v > 0)):
            fail(key, v, ">= 0" if allow_zero else "> 0")


def in_range(obj: Any, key: str, lo: float, hi: float, lo_open: bool = False,
             hi_open: bool = False) -> None:
    """lo <= value <= hi (with open ends where asked); NaN is never in range."""
    v = getattr(obj, key)
    ok = (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    if not ok:
        fail(key, v, f"in {'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}")


def at_least(obj: Any, key: str, lo: float) -> None:
    v = getattr(obj, key)
    if not v >= lo:
        fail(key, v, f">= {lo}")


def one_of(obj: Any, key: str, allowed: Sequence[str]) -> None:
    v = getattr(obj, key)
    if v not in allowed:
        raise ConfigError(key, f"={_show(v)} is not one of: {', '.join(allowed)}")


def vector(obj: Any, key: str, dim: int) -> None:
    """A list of `dim` finite numbers (stored as a tuple)."""
    v = getattr(obj, key)
    if len(v) != dim or not all(math.isfinite(x) for x in v):
        raise ConfigError(key, f"={_show(v)} must be a list of {dim} finite numbers")


# building from plain mappings --------------------------------------------------------------
def build(cls: type[T], values: Mapping[str, Any] | T, prefix: str = "") -> T:
    """The dataclass `cls` from a plain mapping (nested dataclasses and lists of them too).

    Unknown keys are refused (nothing is accepted and ignored); values are converted to the
    annotated types, so a wrong type names its key.
    """
    if isinstance(values, cls):
        return values
    if not isinstance(values, Mapping):
        raise ConfigError(prefix, f"={_show(values)} must be a mapping of "
                                  f"{', '.join(f.name for f in dataclasses.fields(cls))}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(values) - set(fields))
    if unknown:
        key = f"{prefix}.{unknown[0]}" if prefix else unknown[0]
        near = difflib.get_close_matches(unknown[0], list(fields), n=1, cutoff=0.6)
        hint = f"did you mean {prefix + '.' if prefix else ''}{near[0]}? " if near else ""
        raise ConfigError("", f"{key} is not a key of {cls.__name__}: {hint}allowed are "
                              f"{', '.join(fields)}")
    kwargs = {}
    for name in fields:
        key = f"{prefix}.{name}" if prefix else name
        if name not in values:
            f = fields[name]
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError("", f"{key} is missing (a value is required)")
            continue
        kwargs[name] = _convert(hints[name], values[name], key)
    try:
        return cls(**kwargs)
    except ConfigError as err:
        raise err.within(prefix) from None


def _convert(hint: Any, value: Any, key: str) -> Any:
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        (hint,) = [a for a in args if a is not type(None)]
        return _convert(hint, value, key)
    if dataclasses.is_dataclass(hint):
        return build(hint, value, key)
    if origin in (list, tuple):
        # lists, not tuples, in the schemas: OmegaConf makes a tuple node read-only, and
        # Hydra could not merge the YAML presets into it
        if not isinstance(value, (list, tuple)):
            raise ConfigError("", f"{key}={_show(value)} must be a list")
        item = args[0] if args else Any
        return origin(_convert(item, v, f"{key}[{i}]") for i, v in enumerate(value))
    if hint in (float, int, bool, str):
        return _scalar(hint, value, key)
    return value


def _scalar(kind: type, value: Any, key: str) -> Any:
    if kind is bool:
        if not isinstance(value, bool):
            raise ConfigError("", f"{key}={_show(value)} is not a bool (true or false)")
        return value
    if kind is str:
        if not isinstance(value, str):
            raise ConfigError("", f"{key}={_show(value)} is not a string")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError("", f"{key}={_show(value)} is not a valid {kind.__name__}")
    if kind is int:
        if float(value) != int(value):
            raise ConfigError("", f"{key}={value} is not an integer")
        return int(value)
    return float(value)


def as_dict(obj: Any) -> dict:
    """The plain mapping `build` takes back."""
    def plain(v: Any) -> Any:
        if dataclasses.is_dataclass(v):
            return {f.name: plain(getattr(v, f.name)) for f in dataclasses.fields(v)}
        if isinstance(v, (list, tuple)):
            return [plain(x) for x in v]
        return v
    return plain(obj)
