# scaffold — end-to-end tests. SPDX-License-Identifier: MIT
# Run inside Blender (`blender -b --factory-startup --python blender_obj.py -- IN.obj OUT.json OUT.obj`):
# imports IN with Blender's OBJ importer, writes what its materials became (each image texture's
# file, its mapping's location and scale, its normal map's strength) to OUT.json, and exports the
# scene again with Blender's OBJ exporter to OUT.obj, as a TD round-trips a character through Blender.
import json
import os
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.wm.obj_import(filepath=args[0])
materials = {}
for m in bpy.data.materials:
    if not m.node_tree:
        continue
    entry = {"images": [], "normal_strength": None, "mapping": None}
    for n in m.node_tree.nodes:
        if n.type == "TEX_IMAGE" and n.image:
            entry["images"].append(os.path.basename(n.image.filepath))
        elif n.type == "NORMAL_MAP":
            entry["normal_strength"] = n.inputs["Strength"].default_value
        elif n.type == "MAPPING":
            entry["mapping"] = {"location": list(n.inputs["Location"].default_value)[:2], "scale": list(n.inputs["Scale"].default_value)[:2]}
    materials[m.name] = entry
with open(args[1], "w") as f:
    json.dump({"materials": materials}, f)
bpy.ops.wm.obj_export(filepath=args[2], export_materials=True)
