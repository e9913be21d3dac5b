"""The IFC duplex as an OBJ an architect would import into Blender: one object per IFC
product, named as Bonsai names its objects ("IfcDoor/M_Single-Flush:...").

IfcConvert's own OBJ output names its groups "product-<guid>-body" (or the IFC Name with
--use-element-names), which says nothing of the class; Bonsai's "{class}/{Name}" does, and
is what the add-on's door detection reads. Needs ifcopenshell (skipped without it).

    python tests/ifc_house.py OUT.obj
"""

import sys
from pathlib import Path

import pytest

DUPLEX = Path(__file__).resolve().parent / "data" / "real" / "duplex.ifc"
LEFT_OUT = ("IfcSpace", "IfcOpeningElement", "IfcAnnotation")


def bonsai_name(product):
    return f"{product.is_a()}/{product.Name or 'Unnamed'}"


def write_obj(target, source=DUPLEX):
    """Write ``source`` (an IFC file) to ``target`` as OBJ, Z up, world coordinates."""
    import ifcopenshell
    import ifcopenshell.geom

    model = ifcopenshell.open(str(source))
    settings = ifcopenshell.geom.settings()
    settings.set("use-world-coords", True)
    iterator = ifcopenshell.geom.iterator(settings, model, 2, exclude=LEFT_OUT)
    base = 1
    with open(target, "w") as out:
        out.write(f"# {source.name} by ifcopenshell, objects named the Bonsai way\n")
        if iterator.initialize():
            while True:
                shape = iterator.get()
                verts = shape.geometry.verts
                faces = shape.geometry.faces
                out.write(f"o {bonsai_name(model.by_id(shape.id))}\n")
                for i in range(0, len(verts), 3):
                    out.write(f"v {verts[i]:.6f} {verts[i + 1]:.6f} {verts[i + 2]:.6f}\n")
                for i in range(0, len(faces), 3):
                    a, b, c = (base + f for f in faces[i:i + 3])
                    out.write(f"f {a} {b} {c}\n")
                base += len(verts) // 3
                if not iterator.next():
                    break
    return target


def house_obj(folder):
    """The duplex as OBJ in ``folder`` (pytest skips when ifcopenshell is missing)."""
    pytest.importorskip("ifcopenshell", reason="IFC HOUSE NOT BUILT: ifcopenshell missing")
    return write_obj(Path(folder) / "duplex.obj")


if __name__ == "__main__":
    write_obj(Path(sys.argv[1]))
