"""Where the analysis commands write: next to their input unless `--out` says otherwise,
and never over a file another command wrote there.

Each output directory keeps a small manifest of which command wrote which file, so
`graphrl placement --name fig2` cannot replace the `fig2_summary.md` of `graphrl plot`.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from graphrl.files import RunFileError, read_json, write_json

MANIFEST = ".written_by.json"
FIGURES = "figures"  # the default output directory's name, next to the input


def default_out(out: Path | None, paths: list[Path]) -> Path:
    """`--out`, else figures/ inside the one run or sweep directory given, else inside the
    directory that holds all the paths given."""
    if out is not None:
        return out
    dirs = [p if p.is_dir() else p.parent for p in paths]
    if len(dirs) == 1:
        return dirs[0] / FIGURES
    return Path(os.path.commonpath([str(d.resolve()) for d in dirs])) / FIGURES


def _manifest(out: Path) -> dict[str, str]:
    try:
        found = read_json(out / MANIFEST)
    except (RunFileError, FileNotFoundError):
        return {}
    return {str(k): str(v) for k, v in found.items()} if isinstance(found, dict) else {}


def clash(out: Path, command: str, names: Iterable[str]) -> str | None:
    """The one-line error if `out` is a run's own directory (its tables would be replaced)
    or any of `names` in `out` was written by another command."""
    if (out / "run.json").exists() or (out / "snapshot.json").exists():
        return (f"--out {out} is a run's own directory: its tables would be overwritten; "
                f"give another directory (the default is {out / FIGURES})")
    owners = _manifest(out)
    for name in names:
        owner = owners.get(name)
        if owner is not None and owner != command and (out / name).exists():
            return (f"{out / name} was written by `graphrl {owner}`; `graphrl {command}` "
                    "does not overwrite it: choose another --name or --out")
    return None


def record(out: Path, command: str, names: Iterable[str]) -> None:
    """Note `names` in `out` as written by `command`."""
    owners = _manifest(out)
    owners.update({str(n): command for n in names})
    write_json(dict(sorted(owners.items())), out / MANIFEST)
