"""A table of named entries: the one shape behind mjgear's extension points.

The metrics (:mod:`mjgear.simulation.metrics`), the optimization methods
(:mod:`mjgear.optimize.methods`), the material laws (:mod:`mjgear.structure.materials`) and
the certification's landing conditions (:mod:`mjgear.certify.certification`) each keep one
:class:`Registry`; their modules give it the words of their own errors and docs.
"""

from __future__ import annotations

from typing import Generic, Iterator, TypeVar

Entry = TypeVar("Entry")


class Registry(Generic[Entry]):
    """Named entries of one type, in the order they were entered.

    Parameters
    ----------
    kind : str
        What an entry is, in words ("method", "material law"): the errors name it.
    entry_type : type
        The class every entry must be.
    key : str
        The entry's attribute that names it.
    builtin : tuple of str
        Names that cannot be unregistered (the package's own entries).
    """

    def __init__(self, kind: str, entry_type: type, *, key: str = "name", builtin: tuple[str, ...] = ()) -> None:
        self.kind = kind
        self.entry_type = entry_type
        self.key = key
        self.builtin = tuple(builtin)
        self._entries: dict[str, Entry] = {}

    def register(self, entry: Entry) -> Entry:
        """Enter ``entry``: the same entry twice is a no-op; another under a taken name is an error."""
        if not isinstance(entry, self.entry_type):
            raise TypeError(f"{self.kind} must be a {self.entry_type.__name__}; got {type(entry).__name__}.")
        name = getattr(entry, self.key)
        existing = self._entries.get(name)
        if existing is not None and existing != entry:
            raise ValueError(f"a {self.kind} {name!r} is registered already; unregister it first.")
        self._entries[name] = entry
        return entry

    def unregister(self, name: str) -> None:
        """Remove the entry ``name`` (no-op if there is none); a built-in entry stays."""
        if name in self.builtin:
            raise ValueError(f"{name!r} is a built-in {self.kind}; it stays.")
        self._entries.pop(name, None)

    def get(self, name: str) -> Entry | None:
        """The entry ``name``, or None."""
        return self._entries.get(name) if isinstance(name, str) else None

    def names(self) -> tuple[str, ...]:
        return tuple(self._entries)

    def entries(self) -> tuple[Entry, ...]:
        return tuple(self._entries.values())

    def snapshot(self) -> dict[str, Entry]:
        """The table as it stands (for :meth:`restore`)."""
        return dict(self._entries)

    def restore(self, snapshot: dict[str, Entry]) -> None:
        """Put the table back as :meth:`snapshot` saw it."""
        self._entries = dict(snapshot)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)
