#!/usr/bin/env python3
"""Time to a clean frame: flyby against Blender Cycles on the same frame, each against its own reference.

Frame 30 of scenes/dragon.toml (or --frame, --scene) at --size, without the ground, over black:
flyby's exact pose and field of view, its placement of the mesh, the mesh's albedo, the sky and
the key light with its angular diameter. flyby renders it with its default estimator (the shading
cache) and with brute force at --spp; its reference is brute force at --ref samples. Cycles (bpy,
CPU, 2 threads, direct light only = max_bounces 0, adaptive sampling at its default threshold
0.01, no denoiser) renders it at the sample caps of --cycles; its reference is --ref samples
without adaptive sampling. Errors are in 8-bit sRGB levels (Standard view), over the pixel's
worst channel: RMSE, 99th percentile, share of pixels over 2/255. flyby's time is the whole
process (mesh, BVH, cache, frame, PNG); Cycles' is its render call in a loaded scene.

Needs bpy==5.0.1, numpy and pillow (docs/performance.md says how to install them):

    python tests/peers/cycles_equal_error.py target/release/flyby /tmp/cycles-vs-flyby
"""
import argparse
import json
import math
import os
import subprocess
import time
import tomllib

import numpy as np
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("flyby", help="the flyby binary (a release build)")
ap.add_argument("scratch", help="a folder for the frames")
ap.add_argument("--scene", default=os.path.join(REPO, "scenes", "dragon.toml"))
ap.add_argument("--frame", type=int, default=30)
ap.add_argument("--size", default="480x270")
ap.add_argument("--spp", default="16,64,256", help="flyby brute-force sample counts")
ap.add_argument("--cycles", default="16,64,256,1024", help="Cycles' adaptive sample caps")
ap.add_argument("--ref", type=int, default=4096, help="samples of both references")
ap.add_argument("--json", help="also write the rows here")
a = ap.parse_args()
W, H = map(int, a.size.split("x"))
os.makedirs(a.scratch, exist_ok=True)
sc = tomllib.load(open(a.scene, "rb"))

poses = os.path.join(a.scratch, "poses.json")
subprocess.run(
    [a.flyby, "path", a.scene, "--json", poses, "--csv", os.path.join(a.scratch, "poses.csv")],
    check=True,
    capture_output=True,
)
P = json.load(open(poses))
pose, placement = P["poses"][a.frame], P["placement"]


def flyby(tag, sets):
    out = os.path.join(a.scratch, f"flyby_{tag}")
    cmd = [a.flyby, "render", a.scene, "--frames", str(a.frame), "--width", str(W), "--height", str(H),
           "--set", "render.ground=false", "--set", "render.background=[0, 0, 0]",
           "--output", out, "--quiet", "--threads", "2"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(["rm", "-rf", out], check=True)
    t = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    dt = time.perf_counter() - t
    f = [x for x in os.listdir(out) if x.endswith(".png")][0]
    return np.asarray(Image.open(os.path.join(out, f)).convert("RGB")).astype(float), dt


import bpy  # noqa: E402 (after the arguments: --help works without Blender)
import mathutils  # noqa: E402

bpy.ops.wm.read_factory_settings(use_empty=True)
s = bpy.context.scene
s.render.engine = "CYCLES"
s.cycles.device = "CPU"
s.render.threads_mode = "FIXED"
s.render.threads = 2
s.render.resolution_x, s.render.resolution_y, s.render.resolution_percentage = W, H, 100
s.cycles.max_bounces = 0
s.cycles.use_denoising = False
s.render.film_transparent = True
s.view_settings.view_transform = "Standard"
s.view_settings.look = "None"
s.render.image_settings.file_format = "PNG"
s.render.image_settings.color_mode = "RGBA"
s.render.image_settings.color_depth = "8"
mesh_path = os.path.join(os.path.dirname(a.scene), sc["mesh"]["path"])
bpy.ops.wm.obj_import(filepath=mesh_path)
ob = [o for o in s.objects if o.type == "MESH"][0]
# Blender is Z-up; flyby (and OBJ) Y-up: X stays, Y becomes Z, Z becomes -Y.
Z_UP = mathutils.Matrix(((1, 0, 0, 0), (0, 0, -1, 0), (0, 1, 0, 0), (0, 0, 0, 1)))
c, k = placement["centre"], placement["scale"]
# The importer turns the axes in the object's matrix; flyby's placement replaces it.
ob.matrix_world = Z_UP @ mathutils.Matrix.Scale(k, 4) @ mathutils.Matrix.Translation((-c[0], -c[1], -c[2]))
mat = bpy.data.materials.new("albedo")
mat.use_nodes = True
nt = mat.node_tree
nt.nodes.clear()
diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
output = nt.nodes.new("ShaderNodeOutputMaterial")
diffuse.inputs["Color"].default_value = (*sc["mesh"]["color"], 1.0)
nt.links.new(diffuse.outputs[0], output.inputs[0])
ob.data.materials.clear()
ob.data.materials.append(mat)
for p in ob.data.polygons:
    p.use_smooth = True
world = bpy.data.worlds.new("sky")
s.world = world
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Color"].default_value = (*sc["render"]["sky"], 1.0)
for L in sc["render"]["light"]:
    sun = bpy.data.lights.new("sun", "SUN")
    sun.energy = L.get("intensity", 2.5)
    sun.angle = math.radians(L.get("angle_deg", 4))
    lamp = bpy.data.objects.new("sun", sun)
    s.collection.objects.link(lamp)
    towards = (Z_UP @ mathutils.Vector((*L["direction"], 0.0))).xyz.normalized()
    lamp.rotation_euler = towards.to_track_quat("Z", "Y").to_euler()  # a sun shines along its -Z
cd = bpy.data.cameras.new("camera")
cd.sensor_fit = "VERTICAL"
cd.angle_y = math.radians(sc["camera"].get("fov_y_deg", 40))
cam = bpy.data.objects.new("camera", cd)
s.collection.objects.link(cam)
s.camera = cam
M = mathutils.Matrix(pose["world_from_camera"]).to_4x4()
M.translation = pose["position"]
cam.matrix_world = Z_UP @ M


def cycles(spp, adaptive, tag):
    s.cycles.samples = spp
    s.cycles.use_adaptive_sampling = adaptive
    s.cycles.adaptive_threshold = 0.01
    s.render.filepath = os.path.join(a.scratch, f"cycles_{tag}.png")
    t = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    dt = time.perf_counter() - t
    im = np.asarray(Image.open(s.render.filepath).convert("RGBA")).astype(float)
    return im[..., :3] * im[..., 3:4] / 255.0, dt  # over black, as flyby's


def errors(x, ref):
    worst = np.abs(x - ref).max(-1)
    return math.sqrt(((x - ref) ** 2).mean()), float(np.percentile(worst, 99)), float((worst > 2).mean())


rows = []
ref, t = flyby("ref", ['render.estimator="brute-force"', f"render.samples={a.ref}"])
rows.append(("flyby reference (brute force)", a.ref, t, 0.0, 0.0, 0.0))
cached, t = flyby("cached", [])
x = cached
rows.append(("flyby default (cached)", sc["render"].get("samples", 16), t, *errors(x, ref)))
for n in map(int, a.spp.split(",")):
    x, t = flyby(f"brute{n}", ['render.estimator="brute-force"', f"render.samples={n}"])
    rows.append(("flyby brute force", n, t, *errors(x, ref)))
cref, t = cycles(a.ref, False, "ref")
rows.append(("cycles reference", a.ref, t, 0.0, 0.0, 0.0))
for n in map(int, a.cycles.split(",")):
    x, t = cycles(n, True, str(n))
    rows.append(("cycles adaptive", n, t, *errors(x, cref)))

print(f"frame {a.frame} of {os.path.relpath(a.scene, REPO)} at {W}x{H}, no ground, over black; 8-bit sRGB levels")
print(f"{'renderer':30s} {'spp':>5s} {'time s':>8s} {'rmse':>6s} {'p99':>5s} {'>2/255':>7s}")
for r in rows:
    print(f"{r[0]:30s} {r[1]:5d} {r[2]:8.2f} {r[3]:6.2f} {r[4]:5.1f} {100 * r[5]:6.2f}%")
# The two references are two renderers' converged images of one scene:
# how far apart they are says how far either is from the truth.
rmse, p99, over = errors(ref, cref)
signed = float((ref - cref).mean())
print(f"flyby's reference against Cycles': rmse {rmse:.2f}, p99 {p99:.1f}, over 2/255 {100 * over:.2f}%, "
      f"mean signed {signed:+.3f} levels")
rmse, p99, over = errors(cached, cref)
print(f"flyby's default frame against Cycles' reference: rmse {rmse:.2f}, p99 {p99:.1f}, over 2/255 {100 * over:.2f}%, "
      f"mean signed {float((cached - cref).mean()):+.3f} levels")
if a.json:
    keys = ("renderer", "samples", "time_s", "rmse", "p99", "over_2")
    json.dump([dict(zip(keys, r)) for r in rows], open(a.json, "w"), indent=1)
