"""Check a flyby .usda export with Pixar's own library (PyPI `usd-core`).

    python3 tests/interchange/check_usd.py SCENE.usda poses.json

Opens the stage with pxr.Usd (a parse error raises), runs every
registered UsdValidation validator (what `usdchecker` runs), checks the stage metadata, and compares the camera's
world transform at every time code with flyby's pose (1e-9) and its
vertical field of view with the scene's. Prints one line per check; exits
1 on the first failure.
"""
import json
import math
import sys

from pxr import Gf, Usd, UsdGeom, UsdValidation

POSE_TOLERANCE = 1e-9  # f64 numbers written in shortest round-trip form
FOV_TOLERANCE_DEG = 1e-4  # apertures are USD floats (f32)


def fail(message):
    print(f"FAIL {message}")
    sys.exit(1)


def main(usda, poses_json):
    doc = json.load(open(poses_json))
    stage = Usd.Stage.Open(usda)
    if stage is None:
        fail(f"{usda}: Usd.Stage.Open returned nothing")
    # usdchecker's validators (UsdValidation, USD 25.05 and later): every
    # registered validator, errors and warnings alike.
    registry = UsdValidation.ValidationRegistry()
    validators = registry.GetOrLoadAllValidators()
    problems = UsdValidation.ValidationContext(validators).Validate(stage)
    if problems:
        fail(f"{usda}: " + "; ".join(e.GetErrorAsString() for e in problems))
    print(f"ok {usda}: opens (USD {'.'.join(map(str, Usd.GetVersion()))}), "
          f"{len(validators)} validators report nothing")

    fps = doc["camera"]["fps"]
    frames = doc["poses"]
    checks = {
        "upAxis": (UsdGeom.GetStageUpAxis(stage), UsdGeom.Tokens.y),
        "metersPerUnit": (UsdGeom.GetStageMetersPerUnit(stage), 1.0),
        "timeCodesPerSecond": (stage.GetTimeCodesPerSecond(), fps),
        "startTimeCode": (stage.GetStartTimeCode(), frames[0]["frame"]),
        "endTimeCode": (stage.GetEndTimeCode(), frames[-1]["frame"]),
    }
    for name, (got, want) in checks.items():
        if got != want:
            fail(f"{name} is {got}, want {want}")
    print("ok stage metadata: " + ", ".join(f"{k} {v[0]}" for k, v in checks.items()))

    cams = [p for p in stage.Traverse() if p.IsA(UsdGeom.Camera)]
    if len(cams) != 1:
        fail(f"{len(cams)} cameras, want 1")
    cam = UsdGeom.Camera(cams[0])
    xf = UsdGeom.Xformable(cams[0])
    worst = 0.0
    for f in frames:
        t = Usd.TimeCode(f["frame"])
        m = xf.ComputeLocalToWorldTransform(t)
        # USD's matrices act on row vectors: row r is the camera's axis r,
        # row 3 its position.
        for r in range(3):
            for c in range(3):
                worst = max(worst, abs(m[r][c] - f["world_from_camera"][c][r]))
            worst = max(worst, abs(m[3][r] - f["position"][r]))
        fov = cam.GetCamera(t).GetFieldOfView(Gf.Camera.FOVVertical)
        if abs(fov - doc["camera"]["fov_y_deg"]) > FOV_TOLERANCE_DEG:
            fail(f"frame {f['frame']}: vertical field of view {fov}°, want {doc['camera']['fov_y_deg']}°")
        k = doc["intrinsics"]
        aspect = cam.GetCamera(t).aspectRatio
        if abs(aspect - k["width"] / k["height"]) > 1e-6:
            fail(f"frame {f['frame']}: aspect {aspect}, want {k['width'] / k['height']}")
    if worst > POSE_TOLERANCE:
        fail(f"camera transforms differ from flyby's poses by up to {worst:.3g}")
    print(f"ok camera: {len(frames)} time codes, world transforms within {worst:.3g} of flyby's poses, "
          f"vertical fov {doc['camera']['fov_y_deg']}°")

    meshes = [p for p in stage.Traverse() if p.IsA(UsdGeom.Mesh)]
    if len(meshes) != 1:
        fail(f"{len(meshes)} meshes, want 1")
    mesh = UsdGeom.Mesh(meshes[0])
    points = mesh.GetPointsAttr().Get()
    counts = mesh.GetFaceVertexCountsAttr().Get()
    indices = mesh.GetFaceVertexIndicesAttr().Get()
    radius = max(math.sqrt(p[0] ** 2 + p[1] ** 2 + p[2] ** 2) for p in points)
    if set(counts) != {3} or len(indices) != 3 * len(counts) or max(indices) >= len(points):
        fail("the mesh is not a valid triangle list")
    print(f"ok mesh: {len(points)} points, {len(counts)} triangles, bounding radius {radius:.6g}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
