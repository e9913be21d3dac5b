import importlib.util
import os
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]
# Blender must never write into the user's ~/.config/blender from the tests
os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="navcell-blender-"))
HAVE_BPY = importlib.util.find_spec("bpy") is not None


def pytest_collection_modifyitems(items):
    """Without the bpy wheel the core's tests run and the tests marked ``bpy`` skip."""
    if HAVE_BPY:
        return
    skip = pytest.mark.skip(reason="needs Blender's bpy module, not installed here "
                                   "(./dev test sets it up: bpy==5.0.1)")
    for item in items:
        if item.get_closest_marker("bpy"):
            item.add_marker(skip)

