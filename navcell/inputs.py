"""Scene files read into scenes, and baked: IFC through ifcopenshell without Blender,
every other format through Blender's importers (``blender.py``), their chatter kept off
the terminal. Used by ``python -m navcell bake`` and by the cluster's workers."""

import os
import sys
import tempfile
from contextlib import contextmanager

from .blender import SUFFIXES as BLENDER_SUFFIXES
from .blender import mesh_objects, open_scene, scene_mesh
from .build import build
from .ifc import read_ifc
from .scene import Avatar
from .sources import nonfinite_coordinate

READABLE = (*BLENDER_SUFFIXES, ".ifc")   # what bake reads


def one_line(exc):
    """An exception's message on one line."""
    return "; ".join(line.strip() for line in str(exc).splitlines() if line.strip())


def bake_cells(source, avatar, collection=None, names=None, doors="pass", axes=(None, None),
               report=None):
    """The cell structure of one file (an avatar dict): IFC through ifcopenshell without
    Blender, everything else through Blender's importers (``axes``: up, forward).
    ``report``, if given, is the build's progress callback and is told ``note(text)`` of
    the scene, then ``done()``."""
    scene, count = read_scene(source, collection, names, doors, axes)
    if scene.face_count == 0:
        raise ValueError(f"{source}: its {count} objects have no faces to bake")
    if report:
        report.note(f"{scene.face_count} faces from {count} objects")
    cells = build(scene, Avatar(**avatar), progress=report)
    if report:
        report.done()
    if len(cells.pieces) == 0:
        raise ValueError(f"{source}: none of its {scene.face_count} faces has an area on the "
                         "snapping grid: nothing to walk on or be stopped by")
    return cells


def needs_blender(source):
    """True for inputs read by Blender's importers (bpy), False for IFC."""
    return not str(source).lower().endswith(".ifc")


def read_scene(source, collection=None, names=None, doors="pass", axes=(None, None)):
    """(SceneMesh, object count) of one input file."""
    if not needs_blender(source):
        if collection is not None or names is not None:
            raise ValueError(f"{source}: --collection and --objects choose Blender objects; "
                             "an IFC file has none (--doors chooses what to leave out)")
        if axes != (None, None):
            raise ValueError(f"{source}: an IFC file is Z up: --up-axis and --forward-axis "
                             "are for .obj, .fbx, .ply and .stl")
        scene = read_ifc(source, doors=doors)
        return scene, len(scene.objects)
    problem = nonfinite_coordinate(source)
    if problem:
        raise ValueError(f"{source}: {problem}: not a finite number (Blender's importer "
                         "would silently make it 0)")
    return _imported(source, collection, names, axes)


def _imported(source, collection, names, axes):
    """(SceneMesh, object count) of a file opened or imported by Blender, its importer's
    chatter and tracebacks kept off the terminal; an importer's failure is a ValueError."""
    import bpy

    with _quiet():
        try:
            open_scene(source, *axes)
        except RuntimeError as exc:     # what bpy.ops raise for an importer's error
            message = one_line(exc).removeprefix("Error: ")
            raise ValueError(f"{source}: Blender could not read it: {message}") from None
        objects = mesh_objects(bpy.context.view_layer, collection=collection, names=names)
        if not objects:
            raise ValueError(f"{source}: no visible mesh objects to bake")
        try:
            scene = scene_mesh(bpy.context.evaluated_depsgraph_get(), objects)
        except ValueError as exc:
            raise ValueError(f"{source}: {exc}") from None
    return scene, len(objects)


@contextmanager
def _quiet():
    """Send what C code and Python print to the process's stdout and stderr into a
    temporary file while the block runs (Blender's importers print progress, warnings
    and, on a corrupt file, a traceback before they fail)."""
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    saved = [os.dup(1), os.dup(2)]
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 1)
        os.dup2(sink.fileno(), 2)
        try:
            yield
        finally:
            for stream in (sys.stdout, sys.stderr):
                stream.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
