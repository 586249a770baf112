"""Load a flyby .glb in Blender (PyPI `bpy`) and compare its camera with flyby's.

    pip install bpy==5.0.1     # Python 3.11
    python3 tests/interchange/check_blender.py SCENE.glb poses.json

Imports the file with Blender's own glTF importer at flyby's frame rate,
then at every frame compares the camera object's world matrix with flyby's
pose. Blender's importer turns glTF's +Y up into Blender's +Z up, a turn of
+90° about X, so each Blender vector v is compared as C⁻¹ v with C that
turn: the camera position, its view direction (local -Z) and its image up
(local +Y). Exits 1 if any differs by more than TOLERANCE.
"""
import json
import sys

import bpy
from mathutils import Matrix, Vector

TOLERANCE = 1e-5  # glTF keys are f32; Blender keeps its matrices in f32


def main(glb, poses_json):
    doc = json.load(open(poses_json))
    fps = doc["camera"]["fps"]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    if fps != int(fps):
        sys.exit(f"fps {fps}: Blender's scene rate is a whole number (fps / fps_base); set fps_base to compare")
    scene.render.fps = int(fps)
    bpy.ops.import_scene.gltf(filepath=glb)
    cameras = [o for o in bpy.data.objects if o.type == "CAMERA"]
    if len(cameras) != 1:
        sys.exit(f"FAIL {len(cameras)} cameras, want 1")
    cam = cameras[0]
    # The importer puts time 0 on the action's first frame (frame 0).
    start = int(round(cam.animation_data.action.frame_range[0]))
    z_up_from_y_up = Matrix.Rotation(1.5707963267948966, 4, "X")
    back = z_up_from_y_up.inverted()
    worst = 0.0
    for pose in doc["poses"]:
        scene.frame_set(start + pose["frame"])
        m = back @ cam.matrix_world
        r = [[pose["world_from_camera"][i][j] for i in range(3)] for j in range(3)]  # columns
        want = {
            "position": Vector(pose["position"]),
            "view direction": -Vector(r[2]),
            "image up": Vector(r[1]),
        }
        got = {
            "position": m.to_translation(),
            "view direction": m.to_3x3() @ Vector((0, 0, -1)),
            "image up": m.to_3x3() @ Vector((0, 1, 0)),
        }
        for k in want:
            worst = max(worst, (got[k] - want[k]).length)
    verdict = "ok" if worst <= TOLERANCE else "FAIL"
    print(f"{verdict} Blender {bpy.app.version_string}: camera {cam.name!r}, {len(doc['poses'])} frames from frame {start}, "
          f"position, view direction and image up within {worst:.3g} of flyby's poses")
    sys.exit(0 if verdict == "ok" else 1)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
