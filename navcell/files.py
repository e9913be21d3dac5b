"""Writing files so that a failure never leaves a partial one behind, and a write never
replaces what is not a plain file.

Data goes to a temporary file next to the target, named ``.<target name>.<8 hex
digits>.navcell-tmp``, is flushed to the disk and renamed over the target; then the
folder is flushed too, so that after a crash the target is the old file or the new one.
A temporary file that a killed process left behind is removed by the next write of the
same target (one still being written, by a live process, is locked and kept).
"""

import os
import re
import secrets
import stat

try:
    import fcntl
except ImportError:        # Windows: an open file cannot be removed there anyway
    fcntl = None

TEMP_SUFFIX = ".navcell-tmp"
_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISLNK, "a symbolic link"),
          (stat.S_ISCHR, "a device"), (stat.S_ISBLK, "a device"),
          (stat.S_ISFIFO, "a named pipe"), (stat.S_ISSOCK, "a socket"))


class NotAFileError(FileExistsError):
    """The target of a write exists and is not a regular file: it is never replaced."""


def write_atomically(path, data):
    """Write bytes to ``path`` through a temporary file in the same folder and a rename."""
    path = os.fspath(path)
    folder, name = os.path.split(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise FileNotFoundError(f"{path}: no such folder {folder}")
    check_target(path)
    _remove_leftovers(folder, name)
    tmp = os.path.join(folder, f".{name[:200]}.{secrets.token_hex(4)}{TEMP_SUFFIX}")
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(tmp, flags, 0o666)        # the umask applies, as with a plain open()
        try:
            with os.fdopen(fd, "wb") as f:
                if fcntl is not None:
                    fcntl.flock(f, fcntl.LOCK_EX)
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
            check_target(path)
            os.replace(tmp, path)
        except BaseException:
            if os.path.lexists(tmp):
                os.unlink(tmp)
            raise
    except NotAFileError:
        raise
    except OSError as exc:
        # named after the target, not the temporary file next to it (of its own subclass
        # where it has an errno: PermissionError for a read-only folder)
        why = f"cannot write {path}: {exc.strerror or exc}"
        raise (OSError(why) if exc.errno is None else OSError(exc.errno, why)) from exc
    _sync_folder(folder)


def check_target(path):
    """Raise ``NotAFileError`` if ``path`` exists and is not a regular file (a symbolic
    link, even to a file, is not: replacing it would cut the link)."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    if stat.S_ISREG(mode):
        return
    kind = next((what for test, what in _KINDS if test(mode)), "not a regular file")
    raise NotAFileError(f"{path} is {kind}, not a regular file: not replaced (remove it or "
                        "write somewhere else)")


def _remove_leftovers(folder, name):
    """Remove the temporary files of earlier writes of ``name`` whose writer is gone."""
    pattern = re.compile(re.escape(f".{name[:200]}.") + "[0-9a-f]{8}" + re.escape(TEMP_SUFFIX))
    try:
        entries = [e for e in os.scandir(folder) if pattern.fullmatch(e.name)]
    except OSError:
        return
    for entry in entries:
        try:
            if entry.is_file(follow_symlinks=False) and not _being_written(entry.path):
                os.unlink(entry.path)
        except OSError:
            pass      # in use (Windows) or gone already: either way not ours to clean


def _being_written(path):
    """True while a live process holds the lock a writer takes (POSIX)."""
    if fcntl is None:
        return False
    with open(path, "rb") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
    return False


def _sync_folder(folder):
    """Flush the folder's entry for the renamed file (POSIX; not possible on Windows)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass          # some file systems cannot sync a folder; the data itself is synced
    finally:
        os.close(fd)
