"""How close check-roll's whole-frame turn comes to what a path tracer's noise allows.

Mitsuba 3 renders the bundled bunny from keyframe 0's camera as
`mitsuba_rolls.py` does (same scene, 8-bit PNG), eight times at SPP
samples with their own seeds, and once at 2048 samples. From these:

- the Cramér–Rao bound on the turn between two such frames: the Fisher
  information of the turn, a shift and a brightness gain and offset, with
  each pixel's noise variance from the eight renders (plus 1/12, the 8-bit
  rounding, since the two frames of a real turn round differently) and the
  image's gradient from the clean render (not rounded). Two numbers: the bound (every
  pixel weighed by its own noise, as no estimator from two frames can
  beat) and the error of the same least squares with every pixel weighed
  alike (what an unweighted fit of unblurred frames would reach);
- check-roll's own error on the seven pairs of consecutive noisy frames,
  whose true turn is zero: noise alone, no resampling.

    ~/.cache/flyby-peers/bin/python tests/peers/mitsuba_noise_bound.py target/release/flyby /tmp/noise-bound [SPP [WIDTH HEIGHT]]

SPP defaults to 64, the size to 640×360. Set up as for `mitsuba_rolls.py`
(llvm_ad_rgb; Debian's libllvm19 through DRJIT_LIBLLVM_PATH).
"""

import json
import math
import os
import subprocess
import sys

import mitsuba as mi
import mitsuba_bunny
import numpy as np

SEEDS = 8
CLEAN_SPP = 2048


def main():
    flyby, out = sys.argv[1], sys.argv[2]
    spp = int(sys.argv[3]) if len(sys.argv) > 3 else 64
    w, h = (int(sys.argv[4]), int(sys.argv[5])) if len(sys.argv) > 5 else (640, 360)
    mi.set_variant("llvm_ad_rgb")
    camera = mitsuba_bunny.keyframe0_camera(flyby)

    def render(samples, seed, kind=mi.Struct.Type.UInt8):
        s = mitsuba_bunny.scene(camera, (w, h), samples, seed)
        bitmap = mi.Bitmap(mi.render(s, spp=samples, seed=seed))
        return bitmap.convert(mi.Bitmap.PixelFormat.RGB, kind, True)

    folder = os.path.join(out, f"{w}x{h}")
    os.makedirs(folder, exist_ok=True)
    noisy = []
    for k in range(SEEDS):
        bitmap = render(spp, 1000 + k)
        bitmap.write(os.path.join(folder, f"f_{k:02}.png"))
        noisy.append(np.asarray(bitmap).astype(float).mean(axis=2))
    noisy = np.stack(noisy)
    # Not rounded to 8 bits: the rounding's steps are no gradient.
    clean = 255.0 * np.asarray(render(CLEAN_SPP, 7, mi.Struct.Type.Float32)).astype(float).mean(axis=2)

    # Fisher information of (turn, shift x, shift y, gain, offset) for the
    # residual J(W(x)) − a·I(x) − b, whose variance is both frames' noise.
    var = noisy.var(axis=0, ddof=1) + 1.0 / 12.0
    gy, gx = np.gradient(clean)
    yy, xx = np.mgrid[0:h, 0:w].astype(float)
    dx, dy = xx - (w - 1) / 2, yy - (h - 1) / 2
    jac = np.stack([gx * -dy + gy * dx, gx, gy, clean, np.ones_like(clean)], axis=-1).reshape(-1, 5)
    s2 = 2.0 * var.reshape(-1)
    bound = math.sqrt(np.linalg.inv((jac / s2[:, None]).T @ jac)[0, 0])
    h_inv = np.linalg.inv(jac.T @ jac)
    alike = math.sqrt((h_inv @ ((jac * s2[:, None]).T @ jac) @ h_inv)[0, 0])

    report = subprocess.run(
        [flyby, "check-roll", folder, "--fov-y-deg", "36", "--json", "--max-spin-deg", "90"], capture_output=True
    )
    if report.returncode not in (0, 1, 3):
        sys.exit(report.stderr.decode())
    spins = [f["spin_deg"] for f in json.loads(report.stdout)["frames"][1:]]
    rms = math.sqrt(sum(s * s for s in spins) / len(spins))
    print(f"{w}×{h}, {spp} spp: noise {math.sqrt(var.mean()):.2f} levels rms")
    print(f"  bound, each pixel weighed by its noise: {math.degrees(bound):.4f}°")
    print(f"  least squares, pixels alike, unblurred: {math.degrees(alike):.4f}°")
    print(f"  check-roll on {len(spins)} zero turns: rms {rms:.4f}°, worst {max(map(abs, spins)):.4f}°")


if __name__ == "__main__":
    main()
