"""Blender as SkelMo's second renderer (render/blender.h): `skelmo bench render` times it against
SkelMo's rasterizer, `skelmo eval --renderer blender` renders the benchmark's videos with it.

Imports the GLB, applies the normalization SkelMo applies (scale, then translation, under one
parent), and renders frames 0..FRAMES-1 of its first clip with Workbench (textured, Blender's
studio light) through a camera at EYE (glTF coordinates, +Y up) looking at the origin with a
vertical field of view of FOV_Y degrees, one PNG per frame into OUT. The last line is the timing
that skelmo reads back:

    SKELMO_BLENDER load_s=<import + scene setup> render_s=<all frames> frames=<FRAMES>

skelmo runs it from the source tree it was built from, headless under Xvfb:

    xvfb-run -a blender -b --factory-startup --python scripts/blender_render.py -- \
        FILE.glb OUT SIZE FRAMES SCALE TX TY TZ EYE_X EYE_Y EYE_Z FOV_Y
"""
import math
import sys
import time

import numpy

if not hasattr(numpy, "bool"):  # Debian 12: Blender 3.4's glTF importer still uses numpy.bool
    numpy.bool = bool

import bpy
from mathutils import Vector

args = sys.argv[sys.argv.index("--") + 1 :]
glb, out = args[0], args[1]
size, frames = int(args[2]), int(args[3])
scale, tx, ty, tz, eye_x, eye_y, eye_z, fov_y = map(float, args[4:12])


def blender_from_gltf(x, y, z):
    return Vector((x, -z, y))  # glTF (x, y, z), +Y up -> Blender (x, -z, y), +Z up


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
pivot.location = blender_from_gltf(tx, ty, tz)
scene.render.engine = "BLENDER_WORKBENCH"
scene.display.shading.light = "STUDIO"
scene.display.shading.color_type = "TEXTURE"  # textured, as SkelMo renders it
scene.world = bpy.data.worlds.new("backdrop")  # the factory's empty scene has none: black
scene.world.color = (0.55, 0.6, 0.65)
scene.render.resolution_x = scene.render.resolution_y = size
scene.render.resolution_percentage = 100
scene.render.image_settings.file_format = "PNG"
camera = bpy.data.cameras.new("camera")
camera.sensor_fit = "VERTICAL"
camera.angle_y = math.radians(fov_y)
cam = bpy.data.objects.new("camera", camera)
scene.collection.objects.link(cam)
scene.camera = cam
cam.location = blender_from_gltf(eye_x, eye_y, eye_z)
# Looking at the origin, the image's up as close to +Z (glTF +Y) as the view allows.
cam.rotation_euler = (-cam.location).to_track_quat("-Z", "Y").to_euler()
t1 = time.time()
for f in range(frames):
    scene.frame_set(scene.frame_start + f)
    scene.render.filepath = "%s/%04d.png" % (out, f)
    bpy.ops.render.render(write_still=True)
print("SKELMO_BLENDER load_s=%.4f render_s=%.4f frames=%d" % (t1 - t0, time.time() - t1, frames))
