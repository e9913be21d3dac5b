"""The extension: validated and built with Blender's own CLI, installed into a fresh bpy."""

import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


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


def test_zip_carries_no_tests_ci_or_benchmarks(extension_zip):
    import zipfile

    names = zipfile.ZipFile(extension_zip).namelist()
    assert "blender_manifest.toml" in names and "navcell/walker.py" in names
    assert not [n for n in names if n.startswith(("tests/", ".ci/", ".venv/", "out/"))
                or "__pycache__" in n or n.endswith("bench.py") or n == "dev"]


def test_install_bake_save_reload_export_and_disable(extension_zip, tmp_path):
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"))
    done = subprocess.run([sys.executable, str(ROOT / "tests" / "addon_session.py"),
                           str(extension_zip), str(tmp_path)], capture_output=True, text=True,
                          timeout=900, env=env)
    assert done.returncode == 0 and "ADDON OK" in done.stdout, \
        done.stdout[-3000:] + done.stderr[-3000:]
