"""Load flyby's transforms.json with Nerfstudio's own data parser (PyPI nerfstudio).

Usage: check_nerfstudio.py TRANSFORMS_JSON POSES_JSON

- Nerfstudio's `nerfstudio-data` parser reads the file for the train and
  val splits; together they hold every frame once, val as the file's
  `val_filenames`.
- Its cameras, with the parser's own orientation, centring and scale undone,
  are flyby's poses (float32: 1e-5), with the file's intrinsics.
- Its depth loader, at the file's `depth_unit_scale_factor` (Nerfstudio's
  default), and its mask loader read the passes.
Prints "ok ..." lines; exits 1 with the first failure.
"""

import json
import sys
from pathlib import Path

import numpy as np
import torch

# Nerfstudio 1.1.5 decorates helpers with torch.jit.script, which newer
# torch no longer has; the helpers run the same undecorated.
if not hasattr(torch.jit, "script"):
    torch.jit.script = lambda f: f

from nerfstudio.data.dataparsers.nerfstudio_dataparser import NerfstudioDataParserConfig
from nerfstudio.data.utils.data_utils import get_depth_image_from_path, get_image_mask_tensor_from_path

transforms_file, poses_file = map(Path, sys.argv[1:3])
meta = json.loads(transforms_file.read_text())
poses = {Path(f["file_path"]).name: p for f, p in zip(meta["frames"], json.loads(poses_file.read_text())["poses"])}


def fail(why):
    print("FAIL", why)
    sys.exit(1)


# Splatfacto sets load_3D_points; the points come from the file's ply_file_path.
config = NerfstudioDataParserConfig(data=transforms_file, downscale_factor=1, load_3D_points="ply_file_path" in meta)
parser = config.setup()
seen = []
for split in ("train", "val"):
    out = parser.get_dataparser_outputs(split=split)
    names = [Path(f).name for f in out.image_filenames]
    seen += names
    if split == "val" and sorted(names) != sorted(Path(f).name for f in meta["val_filenames"]):
        fail(f"val split {names}")
    cams = out.cameras
    transform = out.dataparser_transform.numpy().astype(np.float64)  # 3x4: applied to c2w
    scale = float(out.dataparser_scale)
    worst = 0.0
    for k, name in enumerate(names):
        c2w = cams.camera_to_worlds[k].numpy().astype(np.float64)
        r = transform[:, :3].T @ c2w[:, :3]
        p = transform[:, :3].T @ (c2w[:, 3] / scale - transform[:, 3])
        pose = poses[name]
        worst = max(worst, float(np.abs(r - np.asarray(pose["world_from_camera"])).max()))
        worst = max(worst, float(np.abs(p - np.asarray(pose["position"])).max()))
        for key, value in (("fx", meta["fl_x"]), ("fy", meta["fl_y"]), ("cx", meta["cx"]), ("cy", meta["cy"])):
            if abs(float(getattr(cams, key)[k]) - value) > 1e-3:
                fail(f"{name}: {key} {float(getattr(cams, key)[k])} against {value}")
    if worst > 1e-5:
        fail(f"{split}: cameras differ from the poses by {worst}")
    print(f"ok {split}: {len(names)} frames, cameras within {worst:.1e} of poses.json")
    depth_files = out.metadata.get("depth_filenames")
    if depth_files is None or out.mask_filenames is None:
        fail(f"{split}: no depth or mask files parsed")
    if out.metadata["depth_unit_scale_factor"] != meta["depth_unit_scale_factor"]:
        fail(f"depth scale {out.metadata['depth_unit_scale_factor']} against {meta['depth_unit_scale_factor']}")
    h, w = int(cams.height[0]), int(cams.width[0])
    depth = get_depth_image_from_path(depth_files[0], h, w, scale_factor=out.metadata["depth_unit_scale_factor"])
    mask = get_image_mask_tensor_from_path(out.mask_filenames[0])
    inside = depth[mask[..., 0]]
    if inside.numel() == 0 or float(inside.min()) <= 0.0:
        fail(f"{split}: depth inside the mask {inside.min() if inside.numel() else 'empty'}")
    print(
        f"ok {split} passes: mask covers {float(mask.float().mean()):.3f} of {Path(out.mask_filenames[0]).name}, "
        f"depth there {float(inside.min()):.3f}..{float(inside.max()):.3f} scene units"
    )
    if "ply_file_path" in meta:
        # The points splatfacto starts from, in the parser's frame: undone, flyby's world.
        xyz = out.metadata.get("points3D_xyz")
        if xyz is None:
            fail(f"{split}: the parser loaded no points from {meta['ply_file_path']}")
        xyz = xyz.numpy().astype(np.float64) / scale
        world = (xyz[:, :3] - transform[:, 3]) @ transform[:, :3]
        lines = (transforms_file.parent / meta["ply_file_path"]).read_text().splitlines()
        ply = np.loadtxt(lines[lines.index("end_header") + 1 :], ndmin=2)
        if ply.shape[0] != xyz.shape[0] or np.abs(world - ply[:, :3]).max() > 1e-5:
            fail(f"{split}: the loaded points differ from the PLY's")
        print(f"ok {split} points: {xyz.shape[0]} from {meta['ply_file_path']}, at the PLY's positions in flyby's world")
if sorted(seen) != sorted(poses):
    fail(f"train + val hold {len(seen)} frames, not each of {len(poses)} once")
print(f"ok splits: {len(seen)} frames, each once")
