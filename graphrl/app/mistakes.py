"""A user's mistakes on the command line, each turned into one line that says the fix: a
mistyped key or preset ("did you mean ...?"), a config directory that is not there, a run
directory that cannot be made."""

from __future__ import annotations

import difflib
import os
import re
import tempfile
from pathlib import Path
from typing import Any

_NO_KEY = re.compile(r"Could not override '([^']+)'")
_NO_OPTION = re.compile(r"Could not find '([^']+)/([^'/]+)'")


def _chain(err: BaseException) -> str:
    """The error's text and its causes' (Hydra names the inner key or value in a cause)."""
    causes, e = [], err
    while e is not None and len(causes) < 4:
        causes.append(str(e))
        e = e.__cause__ or e.__context__
    return " ".join(causes)


def _nearest(word: str, candidates: list[str], n: int = 3) -> list[str]:
    return difflib.get_close_matches(word, sorted(set(candidates)), n=n, cutoff=0.6)


def dotted_keys(node: Any, prefix: str = "") -> list[str]:
    """Every key of a plain (nested dict) config, dotted: `task.penalty`, ..."""
    out = []
    items = node.items() if isinstance(node, dict) else (
        enumerate(node) if isinstance(node, list) else ())
    for key, value in items:
        full = f"{prefix}.{key}" if prefix else str(key)
        out += [full, *dotted_keys(value, full)]
    return out


def mistyped_key(err: BaseException, overrides: list[str], keys: list[str],
                 groups: list[str]) -> str | None:
    """Hydra's "Could not override 'task.penalt'. To append to your config use +..." as one
    line naming the nearest keys of the composed config (`keys`, dotted) or config groups,
    instead of the `+` Hydra offers (graphrl refuses keys its schemas lack)."""
    m = _NO_KEY.search(str(err))
    if not m:
        return None
    key = m.group(1)
    if key in keys:  # the key is there: what failed is a key inside the value given
        inner = re.search(r"Key '(\w+)' not in", _chain(err))
        children = sorted({k[len(key) + 1:].split(".")[0] for k in keys
                           if k.startswith(key + ".")})
        if not inner:
            return None
        return (f"{key}: {inner.group(1)!r} is not one of its keys"
                + (f" ({', '.join(children)})" if children else ""))
    given = next((o for o in overrides if o.split("=", 1)[0].lstrip("+~") == key), key)
    parent, _, leaf = key.rpartition(".")
    if parent and any(k == parent for k in keys):  # a known node: its own keys only
        siblings = [k.rpartition(".")[2] for k in keys if k.rpartition(".")[0] == parent]
        near = [f"{parent}.{k}" for k in _nearest(leaf, siblings)]
        allowed = (f"; {parent} has: {', '.join(sorted(set(siblings)))}" if siblings else
                   f"; {parent} takes no keys")
    else:
        top = [k for k in keys if "." not in k] + groups
        near = _nearest(key, top if not parent else keys)
        allowed = f"; the config's top-level keys and groups: {', '.join(sorted(set(top)))}" \
            if not parent else ""
    hint = f": did you mean {' or '.join(near)}?" if near else allowed
    return f"{given}: {key} is not a key of the config{hint}"


_MERGE = re.compile(r"Error merging override (\S+)")
_NOT_CONVERTED = re.compile(r"Value '(.*?)' of type '\w+' could not be converted to (\w+)")
_NOT_BOOL = re.compile(r"Value '(.*?)' is not a valid bool")


def bad_override(err: BaseException) -> str | None:
    """OmegaConf's "Error merging override ..." as what is wrong with the value and what is
    allowed: a value of the wrong type, a key that cannot be deleted, an index past a list."""
    text = " ".join(_chain(err).split())
    m = _MERGE.search(text)
    if not m:
        return None
    given = m.group(1)
    key = given.split("=", 1)[0].lstrip("+~")
    converted = _NOT_CONVERTED.search(text)
    if converted:
        kind = {"Integer": "an integer", "Float": "a number", "Boolean": "true or false"}.get(
            converted.group(2), converted.group(2).lower())
        return f"{given}: {converted.group(1)!r} is not {kind}; allowed: {kind}"
    not_bool = _NOT_BOOL.search(text)
    if not_bool:
        return f"{given}: {not_bool.group(1)!r} is not true or false; allowed: true, false"
    if "does not support deletion" in text:
        return (f"{given}: {key} cannot be removed, every key of the schema has a value; "
                f"set it instead ({key}=...)")
    if "list index out of range" in text or "is not a subclass of" in text:
        parts = key.split(".")
        at = max((i for i, part in enumerate(parts) if part.isdigit()), default=len(parts) - 1)
        parent = ".".join(parts[:at])
        return (f"{given}: index {parts[at]} is past the end of {parent}; give the whole "
                f"list instead ({parent}=[...])")
    return None


def mistyped_option(err: BaseException) -> str | None:
    """Hydra's "Could not find 'task/mymaze'" with the nearest preset of that group."""
    text = str(err)
    m = _NO_OPTION.search(text)
    if not m:
        return None
    group, name = m.group(1), m.group(2)
    listed = text.split("Available options in", 1)
    options = []
    if len(listed) == 2:
        for line in listed[1].splitlines()[1:]:
            if not line.startswith("\t") or line.strip().startswith("provider="):
                break
            options.append(line.strip())
    options = [o for o in options if not o.endswith("_schema")]
    near = _nearest(name, options)
    hint = f"did you mean {' or '.join(f'{group}={n}' for n in near)}? " if near else ""
    return (f"{group}={name}: no such preset in the config group {group!r}; {hint}"
            f"available: {', '.join(options) or 'none'} (your own presets: --config-dir DIR "
            f"with DIR/{group}/{name}.yaml)")


def missing_config_dirs(search: list[str]) -> str | None:
    """A `--config-dir` (or a `file://` entry of hydra.searchpath) that is not a directory:
    Hydra only warns and then reports every preset of it as missing."""
    for entry in search:
        if not entry.startswith("file://"):
            continue
        path = Path(entry.removeprefix("file://"))
        if not path.is_dir():
            what = "is a file" if path.exists() else "does not exist"
            return (f"--config-dir {str(path)!r} {what}: give the directory that holds your "
                    "own config groups (e.g. my_conf/ with my_conf/task/mymaze.yaml)")
    return None


def unwritable_dir(key: str, directory: str) -> str | None:
    """Whether the run or sweep directory can be made (Hydra would fail with a traceback):
    a directory made and removed again where the nearest existing ancestor is, so that
    nothing is left behind (the directory itself may carry a time stamp Hydra resolves
    anew)."""
    path = Path(directory).absolute()
    if path.is_dir():
        probe_in = path
    else:
        probe_in = next((p for p in path.parents if p.exists()), Path("/"))
    try:
        if not probe_in.is_dir():
            raise NotADirectoryError(20, "Not a directory")
        os.rmdir(tempfile.mkdtemp(dir=probe_in, prefix=".graphrl-probe-"))
    except OSError as err:
        reason = err.strerror or type(err).__name__
        return (f"{key}={directory!r} cannot be created ({reason}): give a directory "
                "you can write to")
    return None
