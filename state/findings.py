"""The last check's findings per scene (not saved with the file) and how the panel words
them."""

import math

import bpy

results = {}     # scene pointer -> the last check's Report (not saved with the file)
LABELS = {"unreachable": "Not reachable", "roofs": "Roof", "low_headroom": "Low headroom",
          "high_risers": "High rise", "steep_ramps": "Ramp over 1:12"}


@bpy.app.handlers.persistent
def forget(*_):
    """A new file: the last file's check results no longer apply."""
    results.clear()


def report_of(scene):
    return results.get(scene.as_pointer())


def finding_text(kind, region, unit):
    """One line of the panel's list: 'Low headroom: 2.3 m² at 3.10 m, 1.79 m free'."""
    value = ""
    if not math.isnan(region.value):
        value = {"low_headroom": f", {region.value:.2f} m free",
                 "high_risers": f", rise {region.value:.2f} m",
                 "steep_ramps": f", 1:{1 / max(region.value, 1e-9):.0f}"}.get(kind, "")
    return f"{LABELS[kind]}: {region.area:.1f} {unit} at {region.level:.2f} m{value}"


def keep(scene, report):
    """Keep ``report`` as the scene's last check."""
    results[scene.as_pointer()] = report
