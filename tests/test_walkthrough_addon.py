"""The walkthrough, Bake IFC File, Record and viewpoints in the installed extension: headless
in a fresh bpy, and in the real GUI Blender."""

import subprocess
import sys
from pathlib import Path

from test_addon import _gui, extension_zip  # noqa: F401  (the fixture, built once per module)

ROOT = Path(__file__).resolve().parent.parent


def test_walkthrough_ifc_bake_record_and_viewpoints(extension_zip, tmp_path):  # noqa: F811
    done = subprocess.run([sys.executable, str(ROOT / "tests" / "walkthrough_session.py"),
                           str(extension_zip), str(tmp_path)], capture_output=True,
                          text=True, timeout=900)
    assert done.returncode == 0 and "WALKTHROUGH OK" in done.stdout, \
        (done.stdout + done.stderr)[-4000:]
