"""The bundled bunny scene as Mitsuba 3 renders it for the roll checks:
keyframe 0's camera of scenes/bunny.toml (from `flyby path`), rolled by
any turn, the bunny placed as flyby places it, two-sided diffuse under the
scene's sky and light, a path tracer with Mitsuba's independent sampler
and Gaussian pixel filter. Imported by `mitsuba_rolls.py` and
`mitsuba_noise_bound.py`; needs `mi.set_variant` first."""

import json
import math
import os
import subprocess

import mitsuba as mi

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def keyframe0_camera(flyby):
    """Keyframe 0's eye, right, up and forward, and the placement (centre, scale)."""
    scene = os.path.join(REPO, "scenes", "bunny.toml")
    poses = json.loads(
        subprocess.run([flyby, "path", scene, "--json", "-", "--csv", os.devnull], check=True, capture_output=True).stdout
    )
    pose = poses["poses"][0]
    m = pose["world_from_camera"]
    return {
        "eye": pose["position"],
        "right": [m[i][0] for i in range(3)],
        "up": [m[i][1] for i in range(3)],
        "forward": [-m[i][2] for i in range(3)],
        "centre": poses["placement"]["centre"],
        "scale": poses["placement"]["scale"],
    }


def scene(camera, size, spp, seed, roll_deg=0.0):
    """The scene seen by `camera` rolled by `roll_deg`, at `size` (w, h)."""
    # A right-handed turn about the camera's +Z (backwards) by the roll:
    # up' = cos·up − sin·right, as flyby's spin counts it.
    a = math.radians(roll_deg)
    up = [math.cos(a) * u - math.sin(a) * r for u, r in zip(camera["up"], camera["right"])]
    eye, forward = camera["eye"], camera["forward"]
    # The bundled scene's light and sky (scenes/bunny.toml).
    light = [-0.6, 1.0, 0.8]
    norm = math.sqrt(sum(v * v for v in light))
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 3},
        "sensor": {
            "type": "perspective",
            "fov": 36.0,
            "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(origin=eye, target=[e + f for e, f in zip(eye, forward)], up=up),
            "film": {"type": "hdrfilm", "width": size[0], "height": size[1], "rfilter": {"type": "gaussian"}},
            "sampler": {"type": "independent", "sample_count": spp, "seed": seed},
        },
        "bunny": {
            "type": "obj",
            "filename": os.path.join(REPO, "scenes", "meshes", "bunny.obj"),
            "to_world": mi.ScalarTransform4f().scale(camera["scale"]).translate([-c for c in camera["centre"]]),
            "bsdf": {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.72, 0.5, 0.34]}}},
        },
        "sky": {"type": "constant", "radiance": {"type": "rgb", "value": [0.3, 0.32, 0.36]}},
        "sun": {
            "type": "directional",
            "direction": [-v / norm for v in light],
            "irradiance": {"type": "rgb", "value": [2.2, 2.2, 2.2]},
        },
    })
