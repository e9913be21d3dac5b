"""Batch bakes on a Dask cluster: ``python -m navcell bake A B ... -o DIR --scheduler ADDRESS``.

One task per input. An input travels to its worker as bytes (a .gltf with the buffers and
images it names beside it), and the baked file comes back as bytes that this machine writes
under -o: the scheduler and the workers need the project's environment, not the files. A
task that fails says why in its result, so the other inputs go on; the exit code is 1 when
any failed.

Inputs read by Blender run bpy inside the worker process: bpy is one Blender per process
that crashes when a second thread uses it, so each worker process runs such tasks one at
a time on one thread of its own, however many threads it has. IFC inputs need no Blender
and run side by side.
"""

import json
import os
import tempfile
import threading
import time
import uuid
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from urllib.parse import unquote

from .fileformat import dumps
from .files import write_atomically
from .inputs import bake_cells, needs_blender
from .optional import require

_blender = []          # this (worker) process's one thread for bpy, made on first use
_blender_made = threading.Lock()
CONNECT_TIMEOUT = "10s"
ENVIRONMENT = (" (the scheduler and the workers must import navcell: start them in the "
               "project's environment, README 'Batch bakes on a Dask cluster')")


def bake_on_cluster(tasks, scheduler, jobs=None, report=None):
    """Bake the CLI's tasks (source, target, avatar, collection, names, doors, axes,
    progress: the workers report none) on the Dask
    scheduler at ``scheduler``, or on a LocalCluster for 'local'; report each file as it
    ends, then a summary table. Returns the exit code: 0, or 1 when any input failed."""
    distributed = require("dask.distributed")
    report = report or _report
    cluster = None
    if scheduler == "local":
        workers = jobs or max(1, min(len(tasks), os.cpu_count() or 1))
        cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                           processes=True, dashboard_address=None)
        address = cluster.scheduler_address
    else:
        if jobs is not None:
            raise ValueError("--jobs sets the processes of --scheduler local; a running "
                             "cluster has the workers it was started with")
        address = scheduler
    try:
        try:
            client = distributed.Client(address, timeout=CONNECT_TIMEOUT)
        except OSError as exc:
            raise ValueError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
        with client:
            return _run(client, distributed, tasks, scheduler, report)
    finally:
        if cluster is not None:
            cluster.close()


def _run(client, distributed, tasks, scheduler, report):
    workers = len(client.nthreads())
    report(f"baking {len(tasks)} input(s) on {scheduler} ({workers} worker(s) now)")
    futures = {}
    run = uuid.uuid4().hex[:8]
    for source, target, avatar, collection, names, doors, axes, _ in tasks:
        # the input rides in the task itself, so that a task whose worker died (a crash
        # in Blender) can run again on another
        name = Path(source).name
        future = client.submit(bake_task, name, input_files(source), avatar, collection,
                               names, doors, axes, pure=False,
                               key=f"navcell-bake-{name}-{run}-{len(futures)}")
        futures[future] = (source, target)
    results = {}
    for done, future in enumerate(distributed.as_completed(futures), 1):
        source, target = futures[future]
        try:
            result = future.result()
        except Exception as exc:  # the worker died or the task could not run at all
            text = " ".join(str(exc).split())   # Dask's messages run over several lines
            result = {"error": f"{type(exc).__name__}: {text}"}
            if "navcell" in text or "deserializ" in text:
                result["error"] += ENVIRONMENT
        if "error" not in result:
            try:
                write_atomically(target, result.pop("data"))
            except OSError as exc:
                result = {"error": f"cannot write {target}: {exc}"}
        results[source] = result
        if "error" in result:
            report(f"[{done}/{len(tasks)}] FAILED {source}: {result['error']}")
        else:
            report(f"[{done}/{len(tasks)}] {source} -> {target}: {result['faces']} faces, "
                   f"{result['cells']} cells, {result['seconds']:.1f} s on {result['worker']}")
    for line in summary([(source, results[source]) for source, *_ in tasks]):
        report(line)
    return 1 if any("error" in r for r in results.values()) else 0


def input_files(source):
    """{file name: bytes} of an input and the files beside it that it needs (a .gltf's
    buffers and images named by relative URI, in its folder or below)."""
    path = Path(source)
    files = {path.name: path.read_bytes()}
    if path.suffix.lower() == ".gltf":
        try:
            gltf = json.loads(files[path.name])
        except (UnicodeDecodeError, json.JSONDecodeError):
            return files   # the importer on the worker says what is wrong with it
        for entry in gltf.get("buffers", []) + gltf.get("images", []):
            uri = entry.get("uri", "") if isinstance(entry, dict) else ""
            if not uri or uri.startswith("data:") or "://" in uri:
                continue
            relative = unquote(uri)
            if _inside(path.parent, relative) and (path.parent / relative).is_file():
                files[relative] = (path.parent / relative).read_bytes()
    return files


def _inside(folder, relative):
    """True when ``relative`` names a file in ``folder`` or below (a file named
    '../../x' must neither be read from nor written to anywhere else)."""
    target = (Path(folder) / relative).resolve()
    return not Path(relative).is_absolute() and target.is_relative_to(Path(folder).resolve())


def bake_task(name, files, avatar, collection, names, doors, axes):
    """On a worker: bake the input ``name`` of ``files``; {'data': .navcell.npz bytes, 'faces',
    'cells', 'seconds', 'worker'}, or {'error': what went wrong} (never raises)."""
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="navcell-bake-") as folder:
        try:
            for relative, data in files.items():
                if not _inside(folder, relative):
                    raise ValueError(f"{name}: refusing to write {relative!r} outside the "
                                     "input's folder")
                target = Path(folder, relative)
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(data)
            source = str(Path(folder, name))
            task = (bake_cells, source, avatar, collection, names, doors, axes)
            cells = _blender_thread().submit(*task).result() if needs_blender(name) \
                else bake_cells(*task[1:])
            data = dumps(cells, "npz")
        except Exception as exc:  # reported per input; the other inputs go on
            # name the input as the user gave it, not the worker's temporary copy
            message = str(exc).replace(str(Path(folder)) + os.sep, "")
            return {"error": f"{type(exc).__name__}: {message}"}
    stats = cells.stats()
    return {"data": data, "faces": stats["faces"], "cells": stats["cells"],
            "seconds": time.perf_counter() - started, "worker": _worker_name()}


def _blender_thread():
    with _blender_made:
        if not _blender:
            _blender.append(ThreadPoolExecutor(1, thread_name_prefix="navcell-bpy"))
    return _blender[0]


def _worker_name():
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return f"pid {os.getpid()}"


def summary(results):
    """The table printed at the end: one row per input, then the totals."""
    rows = [("input", "result", "faces", "cells", "seconds")]
    for source, result in results:
        if "error" in result:
            rows.append((source, "FAILED", "", "", ""))
        else:
            rows.append((source, "ok", f"{result['faces']:,}", f"{result['cells']:,}",
                         f"{result['seconds']:.1f}"))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(cell.ljust(w) if i < 2 else cell.rjust(w)
                       for i, (cell, w) in enumerate(zip(row, widths))).rstrip()
             for row in rows]
    failed = sum("error" in r for _, r in results)
    lines.append(f"{len(results)} input(s): {len(results) - failed} baked, {failed} failed")
    if failed:
        lines += [f"  {source}: {r['error']}" for source, r in results if "error" in r]
    return lines


def _report(line):
    print(line, flush=True)
