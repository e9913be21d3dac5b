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


def test_real_gui_blender_walkthrough_record_and_viewpoints(extension_zip, tmp_path):  # noqa: F811
    """The sub-panel, the walkthrough from it (the camera ends on the gallery at eye height
    5.0), R / W / V / Return in a real modal walk (keys and a viewpoint at eye height 1.6),
    and the jump back to the viewpoint; screenshots of each."""
    out, result, log = _gui(tmp_path, extension_zip, "gui_walkthrough_session.py")
    assert "DONE" in result and "ERROR" not in result, result + log
    assert "Traceback" not in log, log
    lines = {line.split(" ", 1)[0]: line.split()[1:] for line in result.splitlines()}
    walk = lines["WALKTHROUGH"]
    assert int(walk[1]) > 300 and walk[3] == f"1-{walk[1]}", result
    assert [float(v) for v in walk[5:8]] == [18.5, 1.0, 5.0], result
    recorded = lines["RECORDED"]
    assert int(recorded[1]) > 24 and recorded[3] == f"1-{recorded[1]}", result
    assert lines["VIEWPOINTS"] == ["Viewpoint_1:1.600"], result
    assert float(lines["JUMPED"][0]) < 1e-4, result
    for name in ("walkthrough-panel.png", "walkthrough-camera.png",
                 "walkthrough-viewpoints.png"):
        assert (out / name).stat().st_size > 10000, name
