# scaffold — end-to-end tests. SPDX-License-Identifier: MIT
# Run inside Blender (`blender -b --factory-startup --python blender_import.py -- FILE OUT.json
# [SECONDS...]`): imports FILE (.fbx, .glb or .gltf) with Blender's own importer and writes what a TD would look at
# in Blender as JSON: each mesh object's vertices, vertex groups (and how each vertex's weights
# sum, and the most groups a vertex is in), shape keys (and how many vertices each moves), materials and images; the armature's bones;
# how far the armature moves the mesh at rest; and, at each of SECONDS into the first action, each
# bone's head in the world, each shape key's value and the evaluated meshes' extent. Blender is Z up; its FBX importer
# starts an action at frame 1, its glTF importer at frame 0.
import json
import sys

import bpy
import numpy

# Blender 3.4's glTF importer still calls numpy.bool, which numpy 1.24 (Debian 12's) removed.
numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:]
path, out, times = args[0], args[1], [float(t) for t in args[2:]]
bpy.ops.wm.read_factory_settings(use_empty=True)
result = {"imported": False}
gltf = path.endswith((".glb", ".gltf"))
try:
    importer = bpy.ops.import_scene.gltf if gltf else bpy.ops.import_scene.fbx
    result["imported"] = "FINISHED" in importer(filepath=path)
except Exception as e:  # what Blender says of a file it refuses
    result["error"] = str(e)

scene = bpy.context.scene
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
result["fps"] = scene.render.fps / scene.render.fps_base
result["images"] = len(bpy.data.images)
result["actions"] = [a.name for a in bpy.data.actions]
result["bones"] = len(armatures[0].data.bones) if armatures else 0


def extent(points):
    if not points:
        return []
    return [min(p[i] for p in points) for i in range(3)] + [max(p[i] for p in points) for i in range(3)]


def evaluated_points():
    graph = bpy.context.evaluated_depsgraph_get()
    points = []
    for o in meshes:
        e = o.evaluated_get(graph)
        m = e.to_mesh()
        points += [list(e.matrix_world @ v.co) for v in m.vertices]
        e.to_mesh_clear()
    return points


objects = []
rest = [list(o.matrix_world @ v.co) for o in meshes for v in o.data.vertices]
for o in meshes:
    me = o.data
    sums = [sum(g.weight for g in v.groups) for v in me.vertices]
    keys = []
    if me.shape_keys:
        basis = me.shape_keys.key_blocks[0]
        for k in me.shape_keys.key_blocks[1:]:
            moved = sum(1 for a, b in zip(k.data, basis.data) if (a.co - b.co).length > 1e-6)
            keys.append({"name": k.name, "moved": moved})
    influences = max((sum(1 for g in v.groups if g.weight > 0) for v in me.vertices), default=0)
    objects.append({"name": o.name, "vertices": len(me.vertices), "groups": len(o.vertex_groups),
                    "weight_sum": [min(sums), max(sums)] if sums and o.vertex_groups else [],
                    "influences": influences,
                    "shape_keys": keys, "materials": len([m for m in me.materials if m])})
result["objects"] = objects
# Each material's glow as Blender's Principled BSDF holds it: its emission colour and strength.
glows = {}
for m in bpy.data.materials:
    bsdf = m.node_tree.nodes.get("Principled BSDF") if m.node_tree else None
    if bsdf and "Emission" in bsdf.inputs:
        strength = bsdf.inputs["Emission Strength"].default_value if "Emission Strength" in bsdf.inputs else 1.0
        glows[m.name] = list(bsdf.inputs["Emission"].default_value)[:3] + [strength]
result["glows"] = glows
result["empties"] = [o.name for o in bpy.data.objects if o.type == "EMPTY"]
result["extent"] = extent(rest)
if armatures:  # the rest pose, as the armature deforms the mesh in it
    armatures[0].data.pose_position = "REST"
    scene.frame_set(0 if gltf else 1)
    result["rest_moved"] = max((sum((a - b) ** 2 for a, b in zip(p, q)) ** 0.5 for p, q in zip(rest, evaluated_points())), default=0)
    armatures[0].data.pose_position = "POSE"
poses = {}
for t in times:
    f = (0 if gltf else 1) + t * result["fps"]
    scene.frame_set(int(f), subframe=f - int(f))
    pose = {"extent": extent(evaluated_points())}
    if armatures:
        a = armatures[0]
        pose["bones"] = {b.name: list(a.matrix_world @ b.head) for b in a.pose.bones}
    # Each shape key's value as its action has it then.
    shapes = {}
    for o in meshes:
        keys = o.data.shape_keys
        action = keys.animation_data.action if keys and keys.animation_data else None
        for c in action.fcurves if action else []:
            if c.data_path.startswith('key_blocks["') and c.data_path.endswith('"].value'):
                shapes[c.data_path[len('key_blocks["'):-len('"].value')]] = c.evaluate(f)
    pose["shapes"] = shapes
    poses[str(t)] = pose
result["poses"] = poses
with open(out, "w") as f:
    json.dump(result, f)
