# Opens an animated GLB the way a Blender user would and says what Blender sees: the armature's
# bones, the meshes, and each action's frame range. Exit 1 when there is no armature or no action.
# Usage: blender -b --python scripts/blender_check.py -- OUT/animated.glb
import sys

import numpy

if not hasattr(numpy, "bool"):  # Debian 12: Blender 3.4's glTF importer still uses numpy.bool
    numpy.bool = bool

import bpy

path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
for o in armatures:
    print(f"[blender] armature {o.name}: {len(o.data.bones)} bones")
for o in meshes:
    print(f"[blender] mesh {o.name}: {len(o.data.vertices)} vertices")
for a in bpy.data.actions:
    start, end = a.frame_range
    print(f"[blender] action {a.name}: frames {start:g}..{end:g}, {len(a.fcurves)} curves")
if not armatures or not bpy.data.actions:
    print("[blender] no armature or no action in " + path)
    sys.exit(1)
