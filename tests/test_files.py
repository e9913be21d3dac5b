"""Writes (navcell/files.py): never replace what is not a regular file, never leave a
partial file, flush before the rename, clean what a killed writer left."""

import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from navcell.files import TEMP_SUFFIX, NotAFileError, write_atomically

ROOT = Path(__file__).resolve().parent.parent


def leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(TEMP_SUFFIX))


def test_writes_and_replaces_a_regular_file(tmp_path):
    target = tmp_path / "out.png"
    write_atomically(target, b"one")
    write_atomically(str(target), b"two")
    assert target.read_bytes() == b"two" and leftovers(tmp_path) == []


@pytest.mark.parametrize("make, kind", [
    (lambda p: p.symlink_to(p.parent / "elsewhere.png"), "a symbolic link"),
    (lambda p: p.symlink_to(p.parent / "missing.png"), "a symbolic link"),
    (lambda p: p.mkdir(), "a folder"),
    (lambda p: os.mkfifo(p), "a named pipe"),
])
def test_never_replaces_what_is_not_a_regular_file(tmp_path, make, kind):
    (tmp_path / "elsewhere.png").write_bytes(b"keep")
    target = tmp_path / "out.png"
    make(target)
    before = os.lstat(target)
    with pytest.raises(NotAFileError, match=f"is {kind}, not a regular file: not replaced"):
        write_atomically(target, b"new")
    after = os.lstat(target)
    assert (after.st_mode, after.st_ino) == (before.st_mode, before.st_ino)
    assert (tmp_path / "elsewhere.png").read_bytes() == b"keep"
    assert leftovers(tmp_path) == []


def test_never_replaces_a_device():
    device = "/dev/null"
    if not os.path.exists(device):
        pytest.skip("no /dev/null here")
    with pytest.raises(NotAFileError, match="is a device"):
        write_atomically(device, b"new")
    assert stat.S_ISCHR(os.lstat(device).st_mode)


def test_a_missing_folder_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such folder"):
        write_atomically(tmp_path / "nope" / "out.png", b"x")


@pytest.mark.parametrize("fails", ["open", "fsync"])
def test_a_failed_write_names_its_target_and_leaves_nothing(tmp_path, monkeypatch, fails):
    # a read-only folder (the temporary file cannot be made), a full disk (it cannot be
    # flushed): the error is about the target, not the temporary file next to it
    errors = {"open": PermissionError(13, "Permission denied", "x.navcell-tmp"),
              "fsync": OSError(28, "No space left on device")}

    def failing(*args):
        raise errors[fails]

    monkeypatch.setattr(os, fails, failing)
    target = tmp_path / "out.navcell.npz"
    with pytest.raises(type(errors[fails]), match=f"cannot write {target}: "):
        write_atomically(target, b"x" * 1000)
    assert list(tmp_path.iterdir()) == []

def test_data_is_synced_before_the_rename_and_the_folder_after(tmp_path, monkeypatch):
    calls = []
    real_fsync, real_replace = os.fsync, os.replace

    def fsync(fd):
        calls.append("folder" if stat.S_ISDIR(os.fstat(fd).st_mode) else "data")
        real_fsync(fd)

    def replace(a, b):
        calls.append("rename")
        real_replace(a, b)

    monkeypatch.setattr(os, "fsync", fsync)
    monkeypatch.setattr(os, "replace", replace)
    write_atomically(tmp_path / "out.json", b"{}")
    assert calls == ["data", "rename", "folder"]


KILLED_WRITER = """
import os, sys, time
sys.path.insert(0, {root!r})
import navcell.files as files
real_fsync = os.fsync
def stall(fd):
    print("writing", flush=True)
    time.sleep(600)
os.fsync = stall
files.write_atomically({target!r}, b"x" * 1000000)
"""


def test_the_next_write_removes_what_a_killed_writer_left(tmp_path):
    target = tmp_path / "demo.navcell.npz"
    target.write_bytes(b"old")
    child = subprocess.Popen([sys.executable, "-c", KILLED_WRITER.format(
        root=str(ROOT), target=str(target))], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "writing"
        left = leftovers(tmp_path)
        assert len(left) == 1 and left[0].startswith(".demo.navcell.npz.")
        # a live writer's file stays
        write_atomically(tmp_path / "demo.navcell.npz", b"new")
        assert leftovers(tmp_path) == left
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait()
        child.stdout.close()
    assert target.read_bytes() == b"new"
    write_atomically(target, b"newer")
    assert leftovers(tmp_path) == [] and target.read_bytes() == b"newer"


def test_only_its_own_target_and_pattern_are_cleaned(tmp_path):
    stale = [".other.png.0123abcd" + TEMP_SUFFIX, ".out.png.notahex0" + TEMP_SUFFIX,
             "out.png.tmp", ".out.png.0123abcd.tmp"]
    for name in stale:
        (tmp_path / name).write_bytes(b"x")
    (tmp_path / (".out.png.89abcdef" + TEMP_SUFFIX)).write_bytes(b"x")
    time.sleep(0.01)
    write_atomically(tmp_path / "out.png", b"x")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(stale + ["out.png"])
