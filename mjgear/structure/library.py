"""The material library: named materials read from a TOML file (default: the shipped
``data/materials.toml``). The edge between :mod:`mjgear.io` (files) and
:mod:`mjgear.structure.materials` (the physics): neither imports the other."""

from __future__ import annotations

import functools
import os
from pathlib import Path

from mjgear.io import read_toml, resource_path
from mjgear.structure.materials import Material, MaterialEntry, law_names, material_keys, read_material


@functools.lru_cache(maxsize=4)
def _material_library(path: str, laws: tuple[str, ...]) -> dict[str, Material]:
    """Every entry of the library file ``path`` by its law (``law = "<name>"``, any registered
    one; by default a table is "tabulated", else "ramberg_osgood"), values in SI as written.
    Cached by the path and the laws' table (``laws``, its names) it was read with."""
    raw = read_toml(path)
    library: dict[str, Material] = {}
    allowed = set(material_keys())
    for name, entry in raw.items():
        unknown = sorted(set(entry) - allowed)
        if unknown:
            raise ValueError(f"{path}: material {name!r} has unknown keys {unknown}; valid keys: {sorted(allowed)}.")
        library[name] = read_material(MaterialEntry(name, entry, where=f"{path}: material {name!r}"))
    return library


def load_material_library(path: str | os.PathLike[str] | None = None) -> dict[str, Material]:
    """All materials of a library file (default: the shipped ``data/materials.toml``), each by
    its law's reader (:func:`mjgear.structure.materials.read_material`; SI units)."""
    if path is None:
        path = resource_path("data", "materials.toml")
    return dict(_material_library(str(Path(path).resolve()), law_names()))



def get_material(name: str) -> Material:
    """The material called ``name`` from the library ``data/materials.toml``.

    Raises
    ------
    ValueError
        For an unknown name; the message lists the known ones.
    """
    library = load_material_library()
    if name not in library:
        raise ValueError(f"unknown material {name!r}; known materials: {', '.join(sorted(library))}.")
    return library[name]


def material_names() -> list[str]:
    """Names in the material library, sorted."""
    return sorted(load_material_library())
