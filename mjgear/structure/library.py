"""The material library: named materials read from a TOML file (default: the shipped
``data/materials.toml``). The edge between :mod:`mjgear.io` (files) and
:mod:`mjgear.structure.materials` (the physics): neither imports the other."""

from __future__ import annotations

import functools
import os
from pathlib import Path

from mjgear.io import read_toml, resource_path
from mjgear.structure.materials import Material


@functools.lru_cache(maxsize=4)
def _material_library(path: str) -> dict[str, Material]:
    raw = read_toml(path)
    library: dict[str, Material] = {}
    for name, entry in raw.items():
        allowed = {
            "youngs_modulus",
            "poisson_ratio",
            "density",
            "yield_stress",
            "ultimate_stress",
            "ramberg_osgood_n",
            "failure_strain",
            "stress_beyond_ultimate",
            "basis",
            "source",
        }
        unknown = sorted(set(entry) - allowed)
        if unknown:
            raise ValueError(f"{path}: material {name!r} has unknown keys {unknown}; valid keys: {sorted(allowed)}.")
        library[name] = Material.ramberg_osgood(name, **entry)
    return library


def load_material_library(path: str | os.PathLike[str] | None = None) -> dict[str, Material]:
    """All materials of a library file (default: the shipped ``data/materials.toml``)."""
    if path is None:
        path = resource_path("data", "materials.toml")
    return dict(_material_library(str(Path(path).resolve())))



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
