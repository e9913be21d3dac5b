"""The last check's findings per scene (not saved with the file) and how the panel words
them."""

import math

import bpy

from ..navcell.geometry import decimals

results = {}     # scene pointer -> the last check's Report (not saved with the file)
LABELS = {"unreachable": "Not reachable", "roofs": "Roof", "low_headroom": "Low headroom",
          "high_risers": "High rise", "steep_ramps": "Ramp over 1:12"}


@bpy.app.handlers.persistent
def forget(*_):
    """A new file: the last file's check results no longer apply."""
    results.clear()


def report_of(scene):
    return results.get(scene.as_pointer())


SHORT = {"unreachable": "Unreached", "roofs": "Roof", "low_headroom": "Headroom",
         "high_risers": "Rise", "steep_ramps": "Ramp"}


def finding_text(kind, region, metre):
    """One line of the panel's list, short enough for a narrow sidebar (its icon tells the
    kind too): 'Headroom 1.79: 2.3 m² at 3.10' (its value, area and floor height, in
    metres: the scene has ``metre`` units to the metre)."""
    value = ""
    if not math.isnan(region.value):
        # a rise to the millimetre: one of 0.015 over a riser of 0.01 is no 'Rise 0.01'
        value = {"low_headroom": f" {region.value / metre:.2f}",
                 "high_risers": f" {region.value / metre:.3f}",
                 "steep_ramps": f" 1:{1 / max(region.value, 1e-9):.0f}"}.get(kind, "")
    return (f"{SHORT[kind]}{value}: {region.area / metre ** 2:.1f} m² at "
            f"{decimals(region.level / metre)}")


def keep(scene, report):
    """Keep ``report`` as the scene's last check."""
    results[scene.as_pointer()] = report
