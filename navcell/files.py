"""Writing files so that a failure never leaves a partial one behind."""

import os
import tempfile


def write_atomically(path, data):
    """Write bytes to ``path`` through a temporary file in the same folder and a rename."""
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise FileNotFoundError(f"{path}: no such folder {folder}")
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".navcell-", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
