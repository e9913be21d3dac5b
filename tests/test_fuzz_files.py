"""Hostile files: every one is refused with a FormatError, or loads into a structure whose
walk and stats() finish in time. Nothing else may happen: no other exception, no hang, no
code run.

A few hundred cases by default; NAVCELL_FUZZ_CASES=5000 (and NAVCELL_FUZZ_SEED) for more.
"""

import math
import os
import signal
import time
from contextlib import contextmanager

import numpy as np
import pytest
from filefuzz import Payload, cases

import navcell
from navcell.fileformat import loads
from navcell.scenes import SceneBuilder, demo_building

CASES = int(os.environ.get("NAVCELL_FUZZ_CASES", "300"))
SEED = int(os.environ.get("NAVCELL_FUZZ_SEED", "0"))
TIME_BOUND = 30.0        # seconds per case: load, walk and stats (a bomb takes a few)


def course():
    """Small, with every kind of piece: floors, a ramp, walls, a non-planar quad."""
    b = SceneBuilder().floor(-4, -4, 4, 4).box(0, 0, 1, 1, 0, 0.2).ramp(-3, -3, -1, -2, 0, 0.5)
    b.wall(2, -3, 2, 3, 0, 2.5)
    b.face((-3, 1, 0.1), (-1, 1, 0.2), (-1, 3, 0.1), (-3, 3, 0.3))
    return b.mesh()


@pytest.fixture(scope="module")
def bases():
    from filefuzz import Base

    return [Base(navcell.build(demo_building())),
            Base(navcell.build(course(), navcell.Avatar(radius=0.1)))]


@contextmanager
def time_bound(seconds, name):
    def expire(*_):
        raise TimeoutError(f"{name}: did not finish within {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def walk(cells, seed):
    """Place and move a walker a few times, as a user would, and read the stats."""
    rng = np.random.default_rng(seed)
    verts = cells.scene.vertices
    lo, hi = (verts[:, :2].min(axis=0), verts[:, :2].max(axis=0)) if len(verts) else \
        (np.zeros(2), np.ones(2))
    walker = navcell.Walker(cells)
    for _ in range(3):
        x, y = rng.uniform(lo - 1, hi + 1)
        walker.place(x, y)
        for _ in range(4):
            angle = rng.uniform(0, 2 * math.pi)
            walker.move(x + 2 * math.cos(angle), y + 2 * math.sin(angle),
                        slide=bool(rng.integers(0, 2)))
    cells.stats()
    cells.surfaces_at(*rng.uniform(lo, hi))


@pytest.mark.skipif(not hasattr(signal, "setitimer"), reason="needs POSIX timers")
def test_hostile_files_are_refused_or_walk(bases, tmp_path):
    Payload.marker = tmp_path / "a pickle ran"
    outcomes, wrong = {"refused": 0, "walked": 0}, []
    started = time.perf_counter()
    for name, kind, data in cases(bases, SEED, CASES):
        try:
            with time_bound(TIME_BOUND, name):
                try:
                    cells = loads(data, kind, name=name)
                except navcell.FormatError as exc:
                    assert str(exc).startswith(name + ": "), exc
                    outcomes["refused"] += 1
                    continue
                walk(cells, len(data))
                outcomes["walked"] += 1
        except Exception as exc:  # noqa: BLE001 - any other outcome is the finding
            wrong.append(f"{name}: {type(exc).__name__}: {str(exc)[:300]}")
        assert not Payload.marker.exists(), f"{name}: unpickled a payload"
    print(f"{CASES} hostile files in {time.perf_counter() - started:.1f} s: {outcomes}")
    assert not wrong, "\n".join(wrong[:20])
    assert outcomes["refused"] > CASES / 2 and outcomes["walked"] > 0


def test_the_payload_is_real(tmp_path):
    """The pickles the fuzzer plants would run if anything unpickled them."""
    import pickle

    Payload.marker = tmp_path / "ran"
    pickle.loads(pickle.dumps(Payload()))
    assert Payload.marker.exists()
