"""The extension: validated and built with Blender's own CLI, installed into a fresh bpy."""

import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest
from gui import gui_blender

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.bpy


def _bpy_dir():
    """The bpy wheel's folder, where Blender's extension CLI ships."""
    folder = Path(sysconfig.get_paths()["purelib"]) / "bpy"
    if not (folder / "5.0").is_dir():
        pytest.fail(f"the bpy wheel is not installed in {folder.parent}")
    return folder


@pytest.fixture(scope="module")
def extension_zip(tmp_path_factory):
    bpy_dir = _bpy_dir()
    cli = bpy_dir / "5.0/scripts/addons_core/bl_pkg/cli/blender_ext.py"
    tags = bpy_dir / "5.0/scripts/modules/_bpy_internal/extensions/tags.py"
    out = tmp_path_factory.mktemp("zip")
    for args in (["validate", str(ROOT)],
                 ["build", "--source-dir", str(ROOT), "--output-dir", str(out)]):
        done = subprocess.run([sys.executable, str(cli), *args, f"--valid-tags={tags}"],
                              capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stdout + done.stderr
    (zip_path,) = out.glob("*.zip")
    return zip_path


def _gui(tmp_path, extension_zip, script, **env):
    """Run a script in the real GUI Blender (gui-blender, under Xvfb); its result lines.
    ``env`` adds variables passed into it."""
    tool = gui_blender()
    built = subprocess.run([str(tool), "build"], capture_output=True, text=True, timeout=1800)
    if built.returncode != 0:
        pytest.skip("GUI SMOKE TEST NOT RUN: the GUI Blender chroot could not be built: "
                    + (built.stderr or built.stdout)[-500:])
    out = tmp_path / "gui"
    out.mkdir()
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(out / "user"), NAVCELL_ZIP=str(
        extension_zip), NAVCELL_OUT=str(out), **env,
        GUI_BLENDER_PASS_ENV=" ".join(["NAVCELL_ZIP", "NAVCELL_OUT", *env]))
    done = subprocess.run([str(tool), "run", "--", "blender", "--factory-startup", "--python",
                           str(ROOT / "tests" / script)], capture_output=True, text=True,
                          timeout=1200, env=env, cwd=ROOT)
    result = (out / "result.txt").read_text() if (out / "result.txt").exists() else ""
    return out, result, (done.stdout + done.stderr)[-4000:]


def test_real_gui_blender_bakes_from_the_panel(extension_zip, tmp_path):
    """Install, bake through the UI's threaded path, open the NavCell tab, screenshot."""
    out, result, log = _gui(tmp_path, extension_zip, "gui_session.py")
    assert "BAKED faces 165 cells" in result, result + log
    assert "Traceback" not in log, log   # the overlay drew without errors
    assert "UNDO True" in result, result  # undo takes the bake away, redo brings it back
    assert "framed True" in result, result  # the check found something and framed it
    assert (out / "panel.png").stat().st_size > 10000


def test_real_gui_blender_walks_with_real_keys(extension_zip, tmp_path):
    """Held W climbs the stair to the landing (eye 3.4) no faster than walking climbs it,
    however slow the frames, and a second walk stops a body radius short of a wall; Return
    leaves no modal running."""
    out, result, log = _gui(tmp_path, extension_zip, "gui_walk_session.py")
    lines = dict(line.split(" ", 1) for line in result.splitlines() if " " in line)
    assert "STAIRS" in lines and "WALL" in lines, result + log
    stairs = lines["STAIRS"].split()
    assert abs(float(stairs[1]) - 3.4) < 0.01 and float(stairs[3]) <= 1e-3, result
    assert abs(float(stairs[5]) - (9 - 0.25)) < 0.01, result   # on the landing, at the wall
    wall = lines["WALL"].split()
    assert abs(float(wall[1]) - (9 - 0.25)) < 0.01 and wall[5] == "False", result
    assert (out / "walk.png").stat().st_size > 10000


def gui_lines(result):
    return dict(line.split(" ", 1) for line in result.splitlines() if " " in line)


def test_real_gui_no_bake_is_lost(extension_zip, tmp_path):
    """Bake, bake again for the child, Ctrl+Z, Ctrl+Shift+Z (real keys), save, reopen and
    walk with real keys: every step has the bake it should, the walk a child's eye; a check
    from the 3D cursor framed at the child's eye height."""
    out, result, log = _gui(tmp_path, extension_zip, "gui_data_session.py")
    lines = gui_lines(result)
    assert "DONE" in result and "Traceback" not in log, result + log
    assert [lines[k] for k in ("BAKE1", "BAKE2", "UNDO", "REDO")] == ["1.6", "1.0", "1.6",
                                                                       "1.0"], result
    assert lines["REOPEN"] == "problem None eye 1.0", result
    walk = lines["WALK"].split()
    assert abs(float(walk[1]) - 1.0) < 1e-3 and float(walk[3]) > 1.0, result
    framed = lines["FRAMED"].split()
    assert abs(float(framed[1]) - float(framed[3]) - 1.0) < 1e-3, result
    assert lines["STALE"] == "[('part 3', 'gone')] preset CUSTOM", result
    assert (out / "panel.png").stat().st_size > 10000
    assert (out / "finding.png").stat().st_size > 10000


@pytest.fixture(scope="module")
def house(tmp_path_factory):
    """The IFC duplex as OBJ, one object per product named as Bonsai names them."""
    from ifc_house import house_obj

    return house_obj(tmp_path_factory.mktemp("house"))


def test_real_gui_door_passes_then_blocks_and_check_cancels(extension_zip, house, tmp_path):
    """On the IFC house: real W walks through an inner door while doors pass; with
    Pass Through Doors off and Update Changed, the same walk stops at the door and the
    header names it and the rule; a Check of the house ends on a real Esc, keeping none."""
    out, result, log = _gui(tmp_path, extension_zip, "gui_house_session.py",
                            NAVCELL_HOUSE=str(house))
    lines = gui_lines(result)
    assert "DONE" in result and "Traceback" not in log, result + log
    opened, closed = lines["OPEN"].split(), lines["CLOSED"].split()
    assert opened[2:] == ["released", "through"] and float(opened[1]) >= 0.5, result
    assert closed[2:] == ["released", "settled"] and float(closed[1]) < 0, result
    stale = lines["STALE"].split()
    assert int(stale[0]) == 14 and "new" in lines["STALE"], result   # the 14 doors go in
    assert f"stopped by {lines['DOOR']} (wall)" in result, result
    assert lines["CHECKESC"] == "running True report None", result
    for name in ("door_open.png", "door_closed.png", "check_esc.png"):
        assert (out / name).stat().st_size > 10000


def test_zip_carries_no_tests_ci_or_benchmarks(extension_zip):
    import zipfile

    names = zipfile.ZipFile(extension_zip).namelist()
    assert "blender_manifest.toml" in names and "navcell/walker.py" in names
    assert not [n for n in names if n.startswith(("tests/", ".ci/", ".venv/", "out/"))
                or "__pycache__" in n or n.endswith("bench.py") or n == "dev"]


def test_install_bake_save_reload_export_and_disable(extension_zip, tmp_path):
    """Bakes that survive re-baking, undo, redo, save, reopen and appending; damaged ones
    said as such; doors passing; stale objects updated; `navcell demo`'s .blend opened."""
    demo = tmp_path / "demo"
    made = subprocess.run([sys.executable, "-m", "navcell", "demo", "-o", str(demo)],
                          capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert made.returncode == 0 and "demo.blend" in made.stdout, made.stdout + made.stderr
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"))
    done = subprocess.run([sys.executable, str(ROOT / "tests" / "addon_session.py"),
                           str(extension_zip), str(tmp_path), str(demo)], capture_output=True,
                          text=True, timeout=900, env=env)
    assert done.returncode == 0 and "ADDON OK" in done.stdout, \
        done.stdout[-3000:] + done.stderr[-3000:]


def test_walk_operator_driven_with_stand_in_events(extension_zip, tmp_path):
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"))
    done = subprocess.run([sys.executable, str(ROOT / "tests" / "walk_session.py"),
                           str(extension_zip)], capture_output=True, text=True, timeout=900,
                          env=env)
    assert done.returncode == 0 and "WALK OK" in done.stdout, \
        done.stdout[-3000:] + done.stderr[-3000:]
