import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]
# Blender must never write into the user's ~/.config/blender from the tests
os.environ.setdefault("BLENDER_USER_RESOURCES", tempfile.mkdtemp(prefix="navcell-blender-"))
SHARED = ROOT.parent / "shared"
