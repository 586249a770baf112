"""How close check-roll's whole-frame turn comes to what a path tracer's noise allows.

Mitsuba 3 renders the bundled bunny from keyframe 0's camera as
`mitsuba_rolls.py` does (same scene, 8-bit PNG), eight times at SPP
samples with their own seeds, and once at 2048 samples. From these:

- the Cramér–Rao bound on the turn between two such frames: the Fisher
  information of the turn, a shift and a brightness gain and offset, with
  each pixel's noise variance from the eight renders (their sample
  variance scaled so that its inverse is unbiased, plus 1/36, the 8-bit
  rounding of a three-channel mean, since the two frames of a real turn
  round differently) and the image's gradient from the clean render (not
  rounded). It is the bound of an estimator that knew the clean image, so
  no estimator from two noisy frames does better; and how many pixels
  hold half of that information;
- the error of the same least squares with every pixel weighed alike,
  unblurred (the clean gradient);
- a model of check-roll's fit linearised at zero turn (the mean of both
  frames' gradients, each pixel alike), with and without its 1-pixel
  Gaussian blur and with the true noise as weights, on the seven pairs of
  consecutive noisy frames, whose true turn is zero;
- check-roll's own error on those pairs: noise alone, no resampling. The
  pairs share frames, so their rms is itself uncertain by about ±30 %.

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
    # With n renders, E[1/s²] = (n − 1)/(n − 3) · 1/σ².
    n = len(noisy)
    var = noisy.var(axis=0, ddof=1) * (n - 1) / (n - 3) + 1.0 / 36.0
    yy, xx = np.mgrid[0:h, 0:w].astype(float)
    dx, dy = xx - (w - 1) / 2, yy - (h - 1) / 2

    def columns(image, gy, gx):
        return np.stack([gx * -dy + gy * dx, gx, gy, image, np.ones_like(image)], axis=-1).reshape(-1, 5)

    jac = columns(clean, *np.gradient(clean))
    s2 = 2.0 * var.reshape(-1)
    info = jac / s2[:, None]
    bound = math.sqrt(np.linalg.inv(info.T @ jac)[0, 0])
    h_inv = np.linalg.inv(jac.T @ jac)
    alike = math.sqrt((h_inv @ ((jac * s2[:, None]).T @ jac) @ h_inv)[0, 0])
    turn_info = np.sort(jac[:, 0] ** 2 / s2)[::-1]
    half = int(np.searchsorted(np.cumsum(turn_info), 0.5 * turn_info.sum())) + 1

    def blur(image, sigma):
        if sigma == 0:
            return image
        r = int(math.ceil(3 * sigma))
        k = np.exp(-np.arange(-r, r + 1) ** 2 / (2 * sigma * sigma))
        k /= k.sum()
        padded = np.pad(image, r, mode="edge")
        rows = np.apply_along_axis(lambda v: np.convolve(v, k, mode="valid"), 1, padded)
        return np.apply_along_axis(lambda v: np.convolve(v, k, mode="valid"), 0, rows)

    def model_turn(a, b, sigma, weights):
        a, b = blur(a, sigma), blur(b, sigma)
        (ga_y, ga_x), (gb_y, gb_x) = np.gradient(a), np.gradient(b)
        j = columns(a, 0.5 * (ga_y + gb_y), 0.5 * (ga_x + gb_x))
        wj = j * weights.reshape(-1)[:, None]
        return -math.degrees(np.linalg.solve(wj.T @ j, wj.T @ (b - a).reshape(-1))[0])

    def model_rms(sigma, weights):
        turns = [model_turn(noisy[k], noisy[k + 1], sigma, weights) for k in range(n - 1)]
        return math.sqrt(sum(t * t for t in turns) / len(turns))

    alike_w, true_w = np.ones_like(var), 1.0 / var

    report = subprocess.run(
        [flyby, "check-roll", folder, "--fov-y-deg", "36", "--json", "--max-spin-deg", "90"], capture_output=True
    )
    if report.returncode not in (0, 1, 3):
        sys.exit(report.stderr.decode())
    spins = [f["spin_deg"] for f in json.loads(report.stdout)["frames"][1:]]
    rms = math.sqrt(sum(s * s for s in spins) / len(spins))
    print(f"{w}×{h}, {spp} spp: noise {math.sqrt(var.mean()):.2f} levels rms")
    print(f"  bound, each pixel weighed by its noise: {math.degrees(bound):.4f}° (half of it in {half} pixels)")
    print(f"  least squares, pixels alike, unblurred: {math.degrees(alike):.4f}°")
    print(
        f"  model of the fit on {n - 1} zero turns, rms: blur 1 px {model_rms(1.0, alike_w):.4f}°, "
        f"unblurred {model_rms(0.0, alike_w):.4f}°, blur 1 px with the true noise as weights {model_rms(1.0, true_w):.4f}°"
    )
    print(f"  check-roll on {len(spins)} zero turns: rms {rms:.4f}°, worst {max(map(abs, spins)):.4f}°")


if __name__ == "__main__":
    main()
