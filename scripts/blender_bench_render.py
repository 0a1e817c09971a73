"""Blender's half of `skelmo bench render`: the same frames of the same file at the same size.

Imports the GLB, applies the normalization SkelMo applies (scale, then translation, under one
parent), and renders frames 0..FRAMES-1 of its first clip with Workbench (textured) from the
protocol's front camera (vertical field of view 50 degrees, at glTF (0, 0, 2) looking down -z),
one PNG per frame into OUT. The last line is the timing that skelmo reads back:

    SKELMO_BLENDER load_s=<import + scene setup> render_s=<all frames> frames=<FRAMES>

skelmo runs it from the source tree it was built from, headless under Xvfb:

    xvfb-run -a blender -b --factory-startup --python scripts/blender_bench_render.py -- \
        FILE.glb OUT SIZE FRAMES SCALE TX TY TZ
"""
import math
import sys
import time

import numpy

if not hasattr(numpy, "bool"):  # Debian 12: Blender 3.4's glTF importer still uses numpy.bool
    numpy.bool = bool

import bpy

glb, out, size, frames, scale, tx, ty, tz = sys.argv[sys.argv.index("--") + 1 :]
size, frames, scale = int(size), int(frames), float(scale)
bpy.ops.wm.read_factory_settings(use_empty=True)
t0 = time.time()
bpy.ops.import_scene.gltf(filepath=glb)
scene = bpy.context.scene
roots = [o for o in scene.objects if o.parent is None]
pivot = bpy.data.objects.new("normalization", None)
scene.collection.objects.link(pivot)
for o in roots:
    o.parent = pivot
pivot.scale = (scale, scale, scale)
pivot.location = (float(tx), -float(tz), float(ty))  # glTF (x, y, z) -> Blender (x, -z, y)
scene.render.engine = "BLENDER_WORKBENCH"
scene.display.shading.color_type = "TEXTURE"  # textured, as SkelMo renders it
scene.render.resolution_x = scene.render.resolution_y = size
scene.render.resolution_percentage = 100
scene.render.image_settings.file_format = "PNG"
camera = bpy.data.cameras.new("front")
camera.sensor_fit = "VERTICAL"
camera.angle_y = math.radians(50)
cam = bpy.data.objects.new("front", camera)
scene.collection.objects.link(cam)
scene.camera = cam
cam.location = (0, -2, 0)  # glTF (0, 0, 2)
cam.rotation_euler = (math.pi / 2, 0, 0)
t1 = time.time()
for f in range(frames):
    scene.frame_set(scene.frame_start + f)
    scene.render.filepath = "%s/%04d.png" % (out, f)
    bpy.ops.render.render(write_still=True)
print("SKELMO_BLENDER load_s=%.4f render_s=%.4f frames=%d" % (t1 - t0, time.time() - t1, frames))
