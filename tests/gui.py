"""Where the real-GUI tests find their harness (gui-blender: Blender under Xvfb)."""

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def gui_blender():
    """$GUI_BLENDER, else ../shared/tools/gui-blender beside the repository; where there is
    neither, the calling test skips with one line saying so."""
    tool = Path(os.environ.get("GUI_BLENDER") or ROOT.parent / "shared" / "tools" / "gui-blender")
    if not tool.is_file():
        pytest.skip(f"GUI test not run: no GUI harness at {tool} (set GUI_BLENDER to it)")
    return tool
