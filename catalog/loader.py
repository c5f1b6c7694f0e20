"""Loading the cord catalogue: built-in entries and a user's file.

- :func:`builtin_catalog` reads ``catalog/data/*.toml`` (package data, one
  cord per file named ``<id>.toml``) once and returns a shared read-only
  :class:`Catalog`.
- :func:`load_user_cords` reads a file of several cords named by the
  environment variable ``CATAPULT_USER_CORDS`` (TOML ``[[cord]]`` tables or
  a JSON list, in the file format of :mod:`catalog.schema`).
- :func:`load_catalog` combines both into a new, mutable :class:`Catalog`.

No web framework or database is imported here.
"""

from __future__ import annotations

import json
import os
import tomllib
from collections.abc import Iterable, Iterator
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from catalog.cord import Cord
from catalog.schema import CordSpec

__all__ = [
    "USER_CORDS_ENV",
    "CatalogError",
    "CatalogFileError",
    "DuplicateCordError",
    "UnknownCordError",
    "ReadOnlyCatalogError",
    "Catalog",
    "builtin_specs",
    "builtin_catalog",
    "read_cord_file",
    "load_user_cords",
    "load_catalog",
]

#: Environment variable naming a file of extra cords (TOML or JSON).
USER_CORDS_ENV = "CATAPULT_USER_CORDS"

#: The built-in entries' folder, addressed as the (namespace) package
#: ``catalog.data`` so that it resolves next to this module even if another
#: folder named ``catalog`` shadows the top-level package on sys.path.
_DATA_PACKAGE = "catalog.data"
_DATA_LABEL = "catalog/data"


# --------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------
class CatalogError(ValueError):
    """Base class of the catalogue's errors (other than :class:`CordSpecError`)."""


class CatalogFileError(CatalogError):
    """A catalogue file cannot be read or is not laid out as a catalogue file."""


class DuplicateCordError(CatalogError):
    """A cord id is already taken (HTTP: 409 Conflict).

    Attributes
    ----------
    cord_id : str
    existing_origin, new_origin : str
        Where the catalogued cord and the refused one came from.
    """

    def __init__(self, cord_id: str, existing_origin: str, new_origin: str | None = None):
        self.cord_id = cord_id
        self.existing_origin = existing_origin
        self.new_origin = new_origin
        from_new = f" from {new_origin}" if new_origin else ""
        super().__init__(f"cord id '{cord_id}'{from_new} is already in the catalogue ({existing_origin}): "
                         "ids must be unique; choose another id")


class UnknownCordError(KeyError):
    """No cord with this id (HTTP: 404). The message lists the known ids.

    Attributes
    ----------
    cord_id : str
    known_ids : tuple of str
    """

    def __init__(self, cord_id: str, known_ids: Iterable[str]):
        self.cord_id = cord_id
        self.known_ids = tuple(known_ids)
        self.message = (f"no cord with id {cord_id!r} in the catalogue; known ids: "
                        f"{', '.join(self.known_ids) if self.known_ids else '(none)'}")
        super().__init__(self.message)

    def __str__(self) -> str:  # KeyError would print the repr of the message
        return self.message


class ReadOnlyCatalogError(TypeError):
    """The shared built-in catalogue cannot be changed; add to a copy."""


# --------------------------------------------------------------------------
# The catalogue
# --------------------------------------------------------------------------
class Catalog:
    """Cords by id, in the order they were added.

    Parameters
    ----------
    cords : iterable of Cord or CordSpec, optional
        Initial entries (added with :meth:`add`).
    read_only : bool
        Refuse :meth:`add` (the shared :func:`builtin_catalog` is read-only).

    Examples
    --------
    >>> catalog = load_catalog()                       # built-in + CATAPULT_USER_CORDS
    >>> cord = catalog.get("sandow-18")
    >>> cord.loading.force_n(0.5)                      # N, one cord
    820.0
    """

    def __init__(self, cords: Iterable[Cord | CordSpec] = (), *, read_only: bool = False):
        self._cords: dict[str, Cord] = {}
        self._specs: dict[str, CordSpec | None] = {}
        self._origins: dict[str, str] = {}
        self._read_only = False
        for cord in cords:
            self.add(cord)
        self._read_only = read_only

    # -- reading ------------------------------------------------------------
    def get(self, cord_id: str) -> Cord:
        """The cord with this id.

        Raises
        ------
        UnknownCordError
            A ``KeyError`` whose message lists the known ids.
        """
        try:
            return self._cords[cord_id]
        except (KeyError, TypeError):
            raise UnknownCordError(cord_id, self._cords) from None

    def spec(self, cord_id: str) -> CordSpec:
        """The validated catalogue entry of a cord (for display and storage).

        Cords added as a runtime :class:`Cord` are converted with
        :meth:`CordSpec.from_cord`.

        Raises
        ------
        UnknownCordError
        """
        cord = self.get(cord_id)
        spec = self._specs[cord_id]
        if spec is None:
            spec = CordSpec.from_cord(cord)
            self._specs[cord_id] = spec
        return spec

    def origin(self, cord_id: str) -> str:
        """Where a cord came from (a file, ``"added"``, ...)."""
        self.get(cord_id)
        return self._origins[cord_id]

    def all(self) -> list[Cord]:
        """Every cord, in the order added (built-ins first in a loaded catalogue)."""
        return list(self._cords.values())

    @property
    def ids(self) -> tuple[str, ...]:
        """The cord ids, in the order added."""
        return tuple(self._cords)

    @property
    def read_only(self) -> bool:
        return self._read_only

    def __contains__(self, cord_id: object) -> bool:
        return cord_id in self._cords

    def __len__(self) -> int:
        return len(self._cords)

    def __iter__(self) -> Iterator[Cord]:
        return iter(list(self._cords.values()))

    def __repr__(self) -> str:
        flag = ", read_only=True" if self._read_only else ""
        return f"Catalog({len(self)} cords: {', '.join(self._cords)}{flag})"

    # -- changing -----------------------------------------------------------
    def add(self, cord: Cord | CordSpec, *, origin: str = "added") -> Cord:
        """Add a cord; a :class:`CordSpec` is converted with :meth:`CordSpec.to_cord`.

        Parameters
        ----------
        cord : Cord or CordSpec
        origin : str
            Where it came from, shown in conflict messages.

        Returns
        -------
        Cord
            The cord as stored.

        Raises
        ------
        DuplicateCordError
            The id is taken (the catalogue is unchanged).
        ReadOnlyCatalogError
            On the shared built-in catalogue: use ``builtin_catalog().copy()``
            or :func:`load_catalog`.
        TypeError
            Neither a Cord nor a CordSpec.
        """
        if self._read_only:
            raise ReadOnlyCatalogError("this catalogue is read-only (the shared built-in catalogue): add "
                                       "cords to a copy, builtin_catalog().copy(), or use load_catalog()")
        if isinstance(cord, CordSpec):
            spec: CordSpec | None = cord
            runtime = cord.to_cord()
        elif isinstance(cord, Cord):
            spec, runtime = None, cord
        else:
            raise TypeError(f"Catalog.add takes a Cord or a CordSpec, got {type(cord).__name__}")
        if runtime.id in self._cords:
            raise DuplicateCordError(runtime.id, self._origins[runtime.id], origin)
        self._cords[runtime.id] = runtime
        self._specs[runtime.id] = spec
        self._origins[runtime.id] = origin
        return runtime

    def _add_builtin(self, spec: CordSpec, origin: str) -> None:
        cord = spec.to_cord(builtin=True)
        if cord.id in self._cords:
            raise DuplicateCordError(cord.id, self._origins[cord.id], origin)
        self._cords[cord.id] = cord
        self._specs[cord.id] = spec
        self._origins[cord.id] = origin

    def copy(self) -> "Catalog":
        """A mutable copy holding the same (immutable) cords."""
        new = Catalog()
        new._cords = dict(self._cords)
        new._specs = dict(self._specs)
        new._origins = dict(self._origins)
        return new


# --------------------------------------------------------------------------
# Built-in entries
# --------------------------------------------------------------------------
@cache
def builtin_specs() -> tuple[CordSpec, ...]:
    """The built-in entries from ``catalog/data/*.toml``, sorted by diameter then id (read once).

    Raises
    ------
    CatalogFileError
        A file is not valid TOML or is not named after its cord's id.
    CordSpecError
        An entry breaks the schema (a packaging bug).
    """
    folder = resources.files(_DATA_PACKAGE)
    specs = []
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if not entry.name.endswith(".toml"):
            continue
        origin = f"built-in {_DATA_LABEL}/{entry.name}"
        try:
            data = tomllib.loads(entry.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as exc:
            raise CatalogFileError(f"{origin}: not valid TOML: {exc}") from None
        spec = CordSpec.from_dict(data, origin=origin)
        if entry.name != f"{spec.id}.toml":
            raise CatalogFileError(f"{origin}: holds cord '{spec.id}'; a built-in file must be named "
                                   f"after its id: rename it to {spec.id}.toml")
        specs.append(spec)
    return tuple(sorted(specs, key=lambda s: (s.diameter_mm, s.id)))


@cache
def builtin_catalog() -> Catalog:
    """The built-in catalogue, read once and shared (read-only; ``.copy()`` to add cords)."""
    catalog = Catalog()
    for spec in builtin_specs():
        catalog._add_builtin(spec, f"built-in {_DATA_LABEL}/{spec.id}.toml")
    catalog._read_only = True
    return catalog


# --------------------------------------------------------------------------
# User files
# --------------------------------------------------------------------------
def read_cord_file(path: str | os.PathLike[str]) -> list[CordSpec]:
    """Read a file of cords in the catalogue file format.

    TOML (``.toml``): ``[[cord]]`` tables, or one cord at the top level.
    JSON (``.json``): a list of cord objects, ``{"cord": [...]}``, or one cord object.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    list of CordSpec
        In file order.

    Raises
    ------
    CatalogFileError
        Missing or unreadable file, unknown suffix, bad syntax or layout.
    CordSpecError
        A cord breaks the schema (the message names the file, the cord and the field).
    DuplicateCordError
        Two cords in the file share an id.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CatalogFileError(f"cord file {path} does not exist") from None
    except OSError as exc:
        raise CatalogFileError(f"cord file {path} cannot be read: {exc}") from None
    suffix = path.suffix.lower()
    if suffix == ".toml":
        try:
            data: Any = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise CatalogFileError(f"cord file {path}: not valid TOML: {exc}") from None
    elif suffix == ".json":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise CatalogFileError(f"cord file {path}: not valid JSON: {exc}") from None
    else:
        raise CatalogFileError(f"cord file {path}: unknown format {suffix or '(no suffix)'}; "
                               "name it *.toml or *.json")

    if isinstance(data, list):
        entries = data
    elif isinstance(data, dict) and "cord" in data:
        extra = sorted(set(data) - {"cord"})
        if extra:
            raise CatalogFileError(f"cord file {path}: unknown top-level key(s) {', '.join(extra)}; "
                                   "a file of cords holds only [[cord]] tables")
        entries = data["cord"]
        if not isinstance(entries, list):
            raise CatalogFileError(f"cord file {path}: 'cord' must be a list of cords "
                                   "(TOML [[cord]] tables, JSON a list)")
    elif isinstance(data, dict) and "id" in data:
        entries = [data]
    else:
        raise CatalogFileError(f"cord file {path}: no cords found; write each cord as a [[cord]] table "
                               "(TOML) or give a list of cord objects (JSON)")

    specs: list[CordSpec] = []
    seen: dict[str, int] = {}
    for number, entry in enumerate(entries, start=1):
        origin = f"{path}, cord #{number}"
        spec = CordSpec.from_dict(entry, origin=origin)
        if spec.id in seen:
            raise DuplicateCordError(spec.id, f"{path}, cord #{seen[spec.id]}", origin)
        seen[spec.id] = number
        specs.append(spec)
    return specs


def load_user_cords(path: str | os.PathLike[str] | None = None) -> list[CordSpec]:
    """The user's extra cords: from ``path``, else from the file named by ``CATAPULT_USER_CORDS``.

    Returns ``[]`` when neither is set (an empty variable counts as unset).

    Raises
    ------
    CatalogFileError, CordSpecError, DuplicateCordError
        As :func:`read_cord_file`; a missing file names the variable.
    """
    if path is None:
        value = os.environ.get(USER_CORDS_ENV, "").strip()
        if not value:
            return []
        if not Path(value).is_file():
            raise CatalogFileError(f"{USER_CORDS_ENV}={value}: no such file; point it at a TOML or JSON "
                                   "file of cords, or unset it")
        path = value
    return read_cord_file(path)


def load_catalog(user_cords_path: str | os.PathLike[str] | None = None, *, use_env: bool = True) -> Catalog:
    """A new, mutable catalogue: the built-ins plus the user's cords.

    Parameters
    ----------
    user_cords_path : str or path-like, optional
        A cord file; default: the one ``CATAPULT_USER_CORDS`` names (if ``use_env``).
    use_env : bool
        Read ``CATAPULT_USER_CORDS`` when no path is given.

    Raises
    ------
    DuplicateCordError
        A user cord reuses a built-in id (or one earlier in the file).
    CatalogFileError, CordSpecError
        As :func:`read_cord_file`.
    """
    catalog = builtin_catalog().copy()
    if user_cords_path is None and not use_env:
        return catalog
    path = user_cords_path if user_cords_path is not None else os.environ.get(USER_CORDS_ENV, "").strip()
    for number, spec in enumerate(load_user_cords(user_cords_path), start=1):
        catalog.add(spec, origin=f"{path}, cord #{number}")
    return catalog
