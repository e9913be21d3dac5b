"""The storeys of a bake: height bands found once per structure and edit."""

from ..navcell.cells import CellStructure
from ..navcell.picture import storeys
from . import storage

_bands = {}      # (id(cells), version) -> (cells, its storey bands)


def per_structure(cache, cells, make):
    """``make(cells)``, kept in ``cache`` for the last structure and edit asked about."""
    key = (id(cells), cells.version)
    known = cache.get(key)
    if known is None or known[0] is not cells:      # an id may be reused by a new one
        cache.clear()
        known = cache[key] = (cells, make(cells))
    return known[1]


def bands_of(cells):
    """The storey bands [lo, hi) of ``cells``, lowest first."""
    return per_structure(_bands, cells, storeys)


def storey_items(scene):
    """Enum items for the scene's bake's storeys: ('1', 'Storey 1 (lowest)', ...)."""
    try:
        cells = storage.structure(scene)
    except ValueError:
        return []
    if not isinstance(cells, CellStructure):
        return []
    step = cells.avatar.step_height
    return [(str(i + 1), f"Storey {i + 1} " + ("(lowest)" if i == 0 else
                                                f"from {lo + step:.2f}"), "", i + 1)
            for i, (lo, _) in enumerate(bands_of(cells))]


def storey_at(bands, z):
    """The index of the band holding height z (the lowest for none)."""
    return next((i for i, (lo, hi) in enumerate(bands) if lo <= z < hi), 0)
