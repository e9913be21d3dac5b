"""``navcell.build``: the cell structure of a scene (§3.2), made whole at once by the BSP
of ``bsp.py`` or, incrementally, as it is walked (§4.1)."""

from .arguments import WrongType, described, flag
from .cells import CellStructure
from .incremental import IncrementalCells
from .scene import Avatar, SceneMesh


def build(scene, avatar=None, incremental=False, progress=None):
    """The cell structure of ``scene`` for ``avatar`` (defaults: ``Avatar()``).

    ``incremental``: return at once and insert face edges only where the walker goes
    (§4.1, Figure 4); every move gives what the full structure gives. ``progress``, if
    given, is called now and then with the fraction done (0 to 1); an exception it raises
    (``navcell.Cancelled``, say) ends the build.
    """
    _check_arguments(scene, avatar, incremental, progress)
    avatar = avatar or Avatar()
    if incremental:
        return IncrementalCells(scene, avatar)
    return CellStructure.built(scene, avatar, progress)


def _check_arguments(scene, avatar, incremental, progress):
    if not isinstance(scene, SceneMesh):
        raise WrongType(f"build: scene must be a navcell.SceneMesh, got {described(scene)}")
    if avatar is not None and not isinstance(avatar, Avatar):
        raise WrongType(f"build: avatar must be a navcell.Avatar or None, got "
                        f"{described(avatar)}")
    flag("build", "incremental", incremental)
    if progress is not None and not callable(progress):
        raise WrongType(f"build: progress must be a function or None, got "
                        f"{described(progress)}")
