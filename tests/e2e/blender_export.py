# scaffold — end-to-end tests. SPDX-License-Identifier: MIT
# Run inside Blender (`blender -b --factory-startup --python blender_export.py -- IN.fbx OUT.fbx`):
# imports IN with Blender's FBX importer and exports it again with Blender's FBX exporter, as a TD
# hands scaffold a character made in Blender (binary FBX 7.4, its arrays compressed, centimetres),
# every frame keyed (Blender otherwise drops keys it judges near the line between their neighbours).
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.fbx(filepath=args[0])
bpy.ops.export_scene.fbx(filepath=args[1], bake_anim=True, bake_anim_simplify_factor=0.0, add_leaf_bones=False)
