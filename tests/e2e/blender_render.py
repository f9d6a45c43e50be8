# scaffold — end-to-end tests. SPDX-License-Identifier: MIT
# Run inside Blender (`blender -b --factory-startup --python blender_render.py -- FILE.fbx OUT.png
# SECONDS [WIDTH HEIGHT]`): imports FILE with Blender's own FBX importer, sets its first action
# SECONDS in, and renders it with Cycles from the front (orthographic, framed on the posed mesh),
# plain grey, so that Blender's own reading of an FBX scaffold wrote can be set beside scaffold's
# picture of the same moment. docs/images/rigged-blender.png is
# `blender_render.py graphs/out/rigged.fbx rigged-blender.png 1.2 420 490`.
import sys

import bpy
from mathutils import Vector

args = sys.argv[sys.argv.index("--") + 1:]
path, out, seconds = args[0], args[1], float(args[2])
width, height = (int(args[3]), int(args[4])) if len(args) >= 5 else (420, 490)
bpy.ops.wm.read_factory_settings(use_empty=True)
if "FINISHED" not in bpy.ops.import_scene.fbx(filepath=path):
    sys.exit(f"{path}: Blender's FBX importer refused it")

scene = bpy.context.scene
frame = 1 + seconds * scene.render.fps / scene.render.fps_base  # the FBX importer starts an action at frame 1
scene.frame_set(int(frame), subframe=frame - int(frame))

# The posed mesh's extent in the world, for the framing.
graph = bpy.context.evaluated_depsgraph_get()
lo, hi = Vector((1e30,) * 3), Vector((-1e30,) * 3)
material = bpy.data.materials.new("clay")
material.diffuse_color = (0.85, 0.85, 0.85, 1)
for o in [o for o in bpy.data.objects if o.type == "MESH"]:
    o.data.materials.clear()
    o.data.materials.append(material)
    e = o.evaluated_get(graph)
    m = e.to_mesh()
    for v in m.vertices:
        p = e.matrix_world @ v.co
        lo = Vector(map(min, lo, p))
        hi = Vector(map(max, hi, p))
    e.to_mesh_clear()
if lo.x > hi.x:
    sys.exit(f"{path}: no mesh to render")
centre, extent = (lo + hi) / 2, hi - lo

# Blender is Z up and the FBX importer turns a Y-up file's front toward -Y: the camera looks along +Y.
camera = bpy.data.objects.new("front", bpy.data.cameras.new("front"))
camera.data.type = "ORTHO"
# An orthographic camera's scale spans the longer side of the picture.
camera.data.ortho_scale = 1.1 * max(extent.x, extent.z * width / height) * max(1, height / width)
camera.location = (centre.x, lo.y - 2 * max(extent), centre.z)
camera.rotation_euler = (1.5707963, 0, 0)
camera.data.clip_end = 10 * max(extent) + 1
scene.collection.objects.link(camera)
scene.camera = camera
sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
sun.data.energy = 3
sun.data.angle = 0.6  # soft shadows, so that a thigh's shadow on the other does not read as a hole
sun.rotation_euler = (1.1, 0, -0.5)  # from the front, above and to the character's right
scene.collection.objects.link(sun)

scene.world = bpy.data.worlds.new("grey")
scene.world.use_nodes = True
scene.world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.25, 0.25, 0.25, 1)
scene.render.engine = "CYCLES"
scene.cycles.samples = 64
scene.cycles.use_denoising = False  # Debian's Blender is built without OpenImageDenoise
scene.cycles.device = "CPU"
scene.render.resolution_x, scene.render.resolution_y = width, height
scene.render.resolution_percentage = 100
scene.render.image_settings.file_format = "PNG"
scene.render.filepath = out
bpy.ops.render.render(write_still=True)
