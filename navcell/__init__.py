"""NavCell: Steed's cell structure for walking through buildings (VRST 1997).

Plain Python on numpy, no Blender. The API is ``docs/API.md`` of the repository, the walking
rules ``docs/RULES.md``.
"""

from .build import build
from .cells import CellStructure
from .check import Cancelled, Reach, Report, check, reachable
from .fileformat import FormatError, load, save
from .incremental import IncrementalCells
from .scene import PRESETS, Avatar, SceneMesh
from .walker import Step, Stop, Walker

__all__ = ["Avatar", "Cancelled", "CellStructure", "FormatError", "IncrementalCells",
           "PRESETS", "Reach", "Report", "SceneMesh", "Step", "Stop", "Walker", "build",
           "check", "load", "reachable", "save"]
