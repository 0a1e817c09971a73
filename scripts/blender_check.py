# Opens animated GLBs the way a Blender user would and says what Blender sees: the armature's
# bones, the meshes, and each action's frame range; with several files, one summary line each
# ("[blender] FILE: B bones, V vertices, A actions"). Exit 1 when a file has no armature or no
# action.
# Usage: blender -b --python scripts/blender_check.py -- OUT/animated.glb [MORE.glb ...]
import sys

import numpy

if not hasattr(numpy, "bool"):  # Debian 12: Blender 3.4's glTF importer still uses numpy.bool
    numpy.bool = bool

import bpy

paths = sys.argv[sys.argv.index("--") + 1 :]
failed = False
for path in paths:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)
    armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    meshes = [o for o in bpy.data.objects if o.type == "MESH"]
    if len(paths) == 1:
        for o in armatures:
            print(f"[blender] armature {o.name}: {len(o.data.bones)} bones")
        for o in meshes:
            print(f"[blender] mesh {o.name}: {len(o.data.vertices)} vertices")
        for a in bpy.data.actions:
            start, end = a.frame_range
            print(f"[blender] action {a.name}: frames {start:g}..{end:g}, {len(a.fcurves)} curves")
    else:
        bones = sum(len(o.data.bones) for o in armatures)
        vertices = sum(len(o.data.vertices) for o in meshes)
        print(f"[blender] {path}: {bones} bones, {vertices} vertices, "
              f"{len(bpy.data.actions)} actions")
    if not armatures or not bpy.data.actions:
        print("[blender] no armature or no action in " + path)
        failed = True
sys.exit(1 if failed else 0)
