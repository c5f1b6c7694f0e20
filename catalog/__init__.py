"""Cord catalogue: force–strain curves, the runtime cord, the file format and its loaders.

Public names (see ``docs/catalog.md`` for the file format)::

    from catalog import builtin_catalog, load_catalog, Cord, CordSpec
    cord = builtin_catalog().get("sandow-18")
"""

from catalog.cord import Cord
from catalog.curves import CurveRangeError, ForceCurve
from catalog.loader import (
    USER_CORDS_ENV,
    Catalog,
    CatalogError,
    CatalogFileError,
    DuplicateCordError,
    ReadOnlyCatalogError,
    UnknownCordError,
    builtin_catalog,
    builtin_specs,
    load_catalog,
    load_user_cords,
    read_cord_file,
)
from catalog.schema import (
    FIGURES,
    STATUSES,
    CordSpec,
    CordSpecError,
    CurveSpec,
    LinearCurveSpec,
    PointsCurveSpec,
    SourceSpec,
)

__all__ = [
    "FIGURES",
    "STATUSES",
    "USER_CORDS_ENV",
    "Catalog",
    "CatalogError",
    "CatalogFileError",
    "Cord",
    "CordSpec",
    "CordSpecError",
    "CurveRangeError",
    "CurveSpec",
    "DuplicateCordError",
    "ForceCurve",
    "LinearCurveSpec",
    "PointsCurveSpec",
    "ReadOnlyCatalogError",
    "SourceSpec",
    "UnknownCordError",
    "builtin_catalog",
    "builtin_specs",
    "load_catalog",
    "load_user_cords",
    "read_cord_file",
]
