"""File I/O at the edges: resource paths, TOML/JSON/CSV, atomic writes.

``templates/`` and ``data/`` live at the top of the repository. In a source
checkout (or an editable install) they are read from there; in a wheel they are
shipped as the resource packages ``mjgear._templates`` and ``mjgear._data``.
:func:`resource_path` is the one place that resolves them.
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
import tomllib
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any


_RESOURCE_PACKAGES = {"data": "mjgear._data", "templates": "mjgear._templates"}


def resource_path(kind: str, *parts: str) -> Path:
    """Path of a shipped resource: ``resource_path("data", "materials.toml")``.

    Parameters
    ----------
    kind : {"data", "templates"}
        Which resource folder.
    *parts : str
        Path components inside that folder.
    """
    if kind not in _RESOURCE_PACKAGES:
        raise ValueError(f"kind must be one of {sorted(_RESOURCE_PACKAGES)}; got {kind!r}.")
    package_dir = Path(__file__).resolve().parent
    checkout = package_dir.parent / kind
    if (checkout / ".mjgear-resource").is_file():
        base = checkout
    else:  # installed wheel: mjgear._data / mjgear._templates next to this file
        base = package_dir / _RESOURCE_PACKAGES[kind].split(".")[-1]
    path = base.joinpath(*parts)
    if not path.exists():
        raise FileNotFoundError(f"mjgear resource {kind}/{'/'.join(parts)} not found (looked in {base}).")
    return path


def read_toml(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Parse a TOML file; the error names the file."""
    path = Path(path)
    raw = path.read_bytes()
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]  # a UTF-8 byte-order mark (some editors write one): not TOML, but harmless
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        line = raw[: error.start].count(b"\n") + 1
        raise ValueError(f"{path}: not UTF-8 text (TOML must be): byte 0x{raw[error.start]:02x} on line {line}.") from error
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"{path}: invalid TOML: {error}") from error


def writable(folder: str | os.PathLike[str]) -> bool:
    """Whether this process may create files in ``folder``."""
    return os.access(folder, os.W_OK | os.X_OK)


def _umask() -> int:
    """The process's umask (reading it means setting it: set back at once)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextmanager
def atomic_open(path: str | os.PathLike[str], mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """Write ``path`` atomically: to a temporary file in the same folder, then rename.

    A crash mid-write leaves the previous file (or none), never a partial one. The file
    gets the permissions of the user's umask, as any tool's output (the temporary file's
    own are 0600).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(descriptor)
    try:
        with open(temporary, mode, **kwargs) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def write_json(path: str | os.PathLike[str], data: Any) -> Path:
    """Write JSON atomically (indented, UTF-8)."""
    with atomic_open(path, "w", encoding="utf-8") as handle:
        json.dump(data, handle, indent=2, sort_keys=False)
        handle.write("\n")
    return Path(path)


def write_npz(path: str | os.PathLike[str], arrays: dict[str, Any]) -> Path:
    """Write arrays to a compressed ``.npz`` atomically."""
    import numpy as np

    with atomic_open(path, "wb") as handle:
        np.savez_compressed(handle, **arrays)
    return Path(path)


def read_json(path: str | os.PathLike[str]) -> Any:
    """Read a JSON file."""
    with Path(path).open(encoding="utf-8") as handle:
        return json.load(handle)


def write_csv(
    path: str | os.PathLike[str],
    header: Sequence[str],
    rows: Sequence[Sequence[float]],
    *,
    comments: Sequence[str] = (),
) -> Path:
    """Write a CSV atomically, with ``# `` comment lines (provenance, units) first."""
    with atomic_open(path, "w", encoding="utf-8", newline="") as handle:
        for line in comments:
            handle.write(f"# {line}\n")
        writer = csv.writer(handle)
        writer.writerow(header)
        for row in rows:
            writer.writerow([f"{value:.10g}" if isinstance(value, float) else value for value in row])
    return Path(path)
