"""Files of runs, caches and figures: written atomically (temp file, then rename), read
with an error that names the file."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from graphrl.params import ConfigError


def atomic_write(path: Path, write: Callable[[str], Any], suffix: str = ".tmp") -> None:
    """`write(tmp)` into a temp file beside `path`, then renamed onto it: a reader sees the
    old file or the whole new one, never a part. `suffix` ends the temp file's name (for a
    writer that takes the format from it)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    os.chmod(tmp, 0o644)  # mkstemp makes it private; results are meant to be shared
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_table(table: pa.Table, path: Path) -> None:
    atomic_write(Path(path), lambda tmp: pq.write_table(table, tmp))


def write_json(data: dict[str, Any], path: Path) -> None:
    def write(tmp: str) -> None:
        with open(tmp, "w") as f:
            json.dump(data, f, indent=2, sort_keys=True)
            f.write("\n")
    atomic_write(Path(path), write)


def write_text(text: str, path: Path) -> None:
    def write(tmp: str) -> None:
        Path(tmp).write_text(text)
    atomic_write(Path(path), write)


class RunFileError(ConfigError):
    """A run's file is missing, truncated or unreadable: one line naming the file."""


def _first_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return text[0] if text else type(err).__name__


def read_json(path: Path) -> dict[str, Any]:
    """A JSON object from a run directory, or RunFileError naming the file."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise RunFileError(f"{path}: missing") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise RunFileError(f"{path}: truncated or not JSON ({_first_line(err)})") from None
    if not isinstance(data, dict):
        raise RunFileError(f"{path}: not a JSON object")
    return data


def read_parquet(path: Path) -> pa.Table:
    """A parquet table from a run directory, or RunFileError naming the file."""
    path = Path(path)
    if not path.is_file():
        raise RunFileError(f"{path}: missing")
    try:
        return pq.read_table(path)
    except (OSError, pa.ArrowException) as err:
        raise RunFileError(f"{path}: truncated or not parquet ({_first_line(err)})") from None
