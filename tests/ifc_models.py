"""Small IFC models written with ifcopenshell's own authoring API, for tests that must know
every product: a room on a slab, split by a wall with a doorway and its door."""

import numpy as np


def room_with_door(path, unit="MILLIMETERS", schema="IFC4"):
    """Write a model in ``unit`` to ``path``: a slab 10 x 6 m with its top at z = 0, a wall
    along y = 3 (0.2 thick, 2.7 high) with a doorway at x 4.5..5.5 (2.1 high) filled by a
    door, and a space over the south half. Returns {name: GlobalId}."""
    import ifcopenshell
    import ifcopenshell.api as api

    model = ifcopenshell.file(schema=schema)
    project = api.run("root.create_entity", model, ifc_class="IfcProject", name="Test")
    lengths = api.run("unit.add_si_unit", model, unit_type="LENGTHUNIT",
                      prefix="MILLI" if unit == "MILLIMETERS" else None)
    api.run("unit.assign_unit", model, units=[lengths])
    model_context = api.run("context.add_context", model, context_type="Model")
    body = api.run("context.add_context", model, context_type="Model",
                   context_identifier="Body", target_view="MODEL_VIEW", parent=model_context)
    site = api.run("root.create_entity", model, ifc_class="IfcSite", name="Site")
    building = api.run("root.create_entity", model, ifc_class="IfcBuilding", name="House")
    storey = api.run("root.create_entity", model, ifc_class="IfcBuildingStorey",
                     name="Ground")
    api.run("aggregate.assign_object", model, products=[site], relating_object=project)
    api.run("aggregate.assign_object", model, products=[building], relating_object=site)
    api.run("aggregate.assign_object", model, products=[storey], relating_object=building)

    def product(ifc_class, name, representation, at):
        element = api.run("root.create_entity", model, ifc_class=ifc_class, name=name)
        matrix = np.eye(4)
        matrix[:3, 3] = at
        api.run("geometry.edit_object_placement", model, product=element, matrix=matrix,
                is_si=True)
        api.run("geometry.assign_representation", model, product=element,
                representation=representation)
        if ifc_class == "IfcSpace":     # spaces are parts of the storey
            api.run("aggregate.assign_object", model, products=[element],
                    relating_object=storey)
        elif ifc_class != "IfcOpeningElement":   # an opening belongs to its wall
            api.run("spatial.assign_container", model, products=[element],
                    relating_structure=storey)
        return element

    def block(length, thickness, height):
        # a wall representation is a box: length along x, thickness along y, from z = 0
        return api.run("geometry.add_wall_representation", model, context=body,
                       length=length, height=height, thickness=thickness)

    slab = product("IfcSlab", "Floor", block(10.0, 6.0, 0.2), (0.0, 0.0, -0.2))
    wall = product("IfcWall", "Middle wall", block(10.0, 0.2, 2.7), (0.0, 2.9, 0.0))
    opening = product("IfcOpeningElement", "Doorway", block(1.0, 0.4, 2.1),
                      (4.5, 2.8, 0.0))
    api.run("feature.add_feature", model, feature=opening, element=wall)
    door = product("IfcDoor", "Door", block(1.0, 0.05, 2.1), (4.5, 2.975, 0.0))
    api.run("feature.add_filling", model, opening=opening, element=door)
    space = product("IfcSpace", "South room", block(10.0, 2.9, 2.7), (0.0, 0.0, 0.0))
    model.write(str(path))
    return {e.Name: e.GlobalId for e in (slab, wall, door, space, opening)}
