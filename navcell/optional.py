"""The optional packages: ifcopenshell for IFC input, dask.distributed for cluster bakes.

Imported only where they are needed, so that everything else works without them.
"""

import importlib


class MissingDependency(ImportError):
    """An optional package is not installed; the message says what needs it and how to
    install it."""


INSTALL = {
    "ifcopenshell": "reading IFC files needs ifcopenshell: `pip install ifcopenshell` in "
                    "the Python that runs NavCell (in Blender: enable the Bonsai extension, "
                    "which brings it)",
    "dask.distributed": "baking on a Dask cluster needs dask.distributed: "
                        "`pip install \"dask[distributed]\"` in the Python that runs NavCell",
}


def require(module):
    """Import one of the optional packages, or raise MissingDependency saying how to get it."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependency(f"{INSTALL[module]} ({exc})") from None
