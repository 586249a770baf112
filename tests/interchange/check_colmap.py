"""Check flyby's dataset export with COLMAP's own library (PyPI pycolmap).

Usage: check_colmap.py SPARSE_DIR IMAGES_DIR TRANSFORMS_JSON POSES_JSON

- The text model loads with pycolmap.Reconstruction.
- Every observation of points3D.txt is where COLMAP projects its point
  (0.01 px) and inside flyby's rendered object mask (masks/NAME.png).
- The camera centres are flyby's positions (poses.json) to 1e-9.
- transforms.json's matrices and intrinsics, used as Nerfstudio uses them
  (camera-to-world, OpenGL axes), project every point as COLMAP does, to
  1e-6 px, and each frame's seen points onto its mask.
Prints "ok ..." lines; exits 1 with the first failure.
"""

import json
import sys
from pathlib import Path

import numpy as np
import pycolmap
from PIL import Image

sparse, images_dir, transforms_file, poses_file = map(Path, sys.argv[1:5])
rec = pycolmap.Reconstruction(str(sparse))
poses = {p["frame"]: p for p in json.loads(poses_file.read_text())["poses"]}
transforms = json.loads(transforms_file.read_text())


def fail(why):
    print("FAIL", why)
    sys.exit(1)


def cam_from_world(image):
    # pycolmap >= 3.12 makes it a method (images belong to frames of rigs).
    c = image.cam_from_world
    return c() if callable(c) else c


if len(rec.cameras) != 1 or len(rec.images) != len(poses):
    fail(f"{len(rec.cameras)} cameras, {len(rec.images)} images for {len(poses)} poses")
camera = next(iter(rec.cameras.values()))
if camera.model.name != "PINHOLE":
    fail(f"camera model {camera.model.name}")
print(f"ok model: {len(rec.images)} images, {len(rec.points3D)} points, camera {camera.model.name} {camera.width}x{camera.height}")

# Camera centres against flyby's poses.
worst_centre = 0.0
frame_of = {}
for image_id, image in rec.images.items():
    frame = image_id - 1
    frame_of[image_id] = frame
    centre = np.asarray(image.projection_center())
    worst_centre = max(worst_centre, float(np.abs(centre - np.asarray(poses[frame]["position"])).max()))
if worst_centre > 1e-9:
    fail(f"camera centres differ from the poses by {worst_centre}")
print(f"ok centres: within {worst_centre:.1e} of poses.json")

# Observations: projection and mask.
masks = {}
worst_px = 0.0
observations = 0
outside_mask = []
for point_id, point in rec.points3D.items():
    for element in point.track.elements:
        image = rec.images[element.image_id]
        p2d = image.points2D[element.point2D_idx]
        if p2d.point3D_id != point_id:
            fail(f"point {point_id}: image {element.image_id} observation {element.point2D_idx} names point {p2d.point3D_id}")
        projected = camera.img_from_cam(cam_from_world(image) * point.xyz)
        worst_px = max(worst_px, float(np.abs(np.asarray(projected) - np.asarray(p2d.xy)).max()))
        name = Path(image.name).stem + ".png"
        if name not in masks:
            masks[name] = np.asarray(Image.open(images_dir / "masks" / name))
        x, y = (int(np.floor(c)) for c in p2d.xy)
        if masks[name][y, x] == 0:
            outside_mask.append((point_id, image.name, p2d.xy))
        observations += 1
if worst_px > 0.01:
    fail(f"an observation is {worst_px} px from COLMAP's projection")
if outside_mask:
    fail(f"{len(outside_mask)} of {observations} observations fall outside the object mask, e.g. {outside_mask[:3]}")
print(f"ok tracks: {observations} observations within {worst_px:.1e} px of COLMAP's projection, all inside the mask")

# transforms.json as Nerfstudio reads it, against COLMAP's projection.
K = np.array([[transforms["fl_x"], 0, transforms["cx"]], [0, transforms["fl_y"], transforms["cy"]], [0, 0, 1]])
flip = np.diag([1.0, -1.0, -1.0])  # OpenGL camera axes to OpenCV's
xyz = np.array([p.xyz for p in rec.points3D.values()])
worst_tf = 0.0
by_name = {image.name: image for image in rec.images.values()}
for frame in transforms["frames"]:
    c2w = np.asarray(frame["transform_matrix"])
    image = by_name[Path(frame["file_path"]).name]
    r = flip @ c2w[:3, :3].T
    t = -r @ c2w[:3, 3]
    cam = xyz @ r.T + t
    front = cam[:, 2] > 0
    uv = (cam[front] @ K.T)[:, :2] / cam[front][:, 2:3]
    colmap_uv = np.array([camera.img_from_cam(cam_from_world(image) * p) for p in xyz[front]])
    worst_tf = max(worst_tf, float(np.abs(uv - colmap_uv).max()))
    # The points this frame sees, projected by transforms.json, on the mask.
    seen = {rec.points3D[p.point3D_id].xyz.tobytes() for p in image.points2D if p.has_point3D()}
    mask = masks.get(Path(image.name).stem + ".png")
    if mask is None:
        mask = np.asarray(Image.open(images_dir / "masks" / (Path(image.name).stem + ".png")))
    for point, (u, v) in zip(xyz[front], uv):
        if point.tobytes() in seen and mask[int(np.floor(v)), int(np.floor(u))] == 0:
            fail(f"transforms.json puts a point {image.name} sees at ({u}, {v}), off its mask")
if worst_tf > 1e-6:
    fail(f"transforms.json projects {worst_tf} px from COLMAP")
print(f"ok transforms.json: {len(transforms['frames'])} frames project within {worst_tf:.1e} px of COLMAP, seen points on the mask")
