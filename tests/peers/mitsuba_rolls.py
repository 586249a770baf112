#!/usr/bin/env python3
"""Planted turns in frames another renderer made, through `flyby check-roll`.

Mitsuba 3 (PyPI `mitsuba`, path tracer, its own noise in every frame)
renders the bundled bunny scene from keyframe 0's camera, rolled about its
view axis by 0, 0.05, 0.15, ... degrees, so that the turns between
consecutive frames are 0.05°, 0.1°, 0.25°, 0.5°, 1°, 2° and 3°, at 640×360
and 455×256. Each of SETS sets of such frames has its own seeds. check-roll
measures each folder (`--fov-y-deg 36`) and the script prints, by size, the
worst and RMS error against the planted turns over all sets and how often
the 95 % interval covers them.

    python3 -m venv ~/.cache/flyby-peers
    ~/.cache/flyby-peers/bin/pip install mitsuba==3.9.1 numpy
    ~/.cache/flyby-peers/bin/python tests/peers/mitsuba_rolls.py target/release/flyby /tmp/mitsuba-rolls [SPP [SETS [VARIANT]]]

SPP defaults to 64, SETS to 1, VARIANT to scalar_rgb; llvm_ad_rgb is many
times faster (on Debian with LLVM 14 it needs Debian's libllvm19 and
`DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1`).
"""


import json
import math
import os
import subprocess
import sys

import mitsuba as mi
import mitsuba_bunny

TURNS = [0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 3.0]
SIZES = [(640, 360), (455, 256)]


def main():
    flyby, out = sys.argv[1], sys.argv[2]
    spp = int(sys.argv[3]) if len(sys.argv) > 3 else 64
    sets = int(sys.argv[4]) if len(sys.argv) > 4 else 1
    mi.set_variant(sys.argv[5] if len(sys.argv) > 5 else "scalar_rgb")
    camera = mitsuba_bunny.keyframe0_camera(flyby)
    rolls = [0.0]
    for t in TURNS:
        rolls.append(rolls[-1] + t)
    print(f"{'size':>9} {'turns':>5} {'worst °':>9} {'rms °':>9} {'mean ± °':>9} {'covered':>8}")
    for w, h in SIZES:
        errors, widths, methods = [], [], []
        for n in range(sets):
            folder = os.path.join(out, f"{w}x{h}", f"set{n}")
            os.makedirs(folder, exist_ok=True)
            for k, roll in enumerate(rolls):
                seed = k + 1 + 100 * n
                s = mitsuba_bunny.scene(camera, (w, h), spp, seed, roll)
                img = mi.render(s, spp=spp, seed=seed)
                mi.util.write_bitmap(os.path.join(folder, f"f_{k:02}.png"), img)
            report = subprocess.run(
                [flyby, "check-roll", folder, "--fov-y-deg", "36", "--json", "--max-spin-deg", "90"],
                capture_output=True,
            )
            if report.returncode not in (0, 1, 3):
                sys.exit(report.stderr.decode())
            frames = json.loads(report.stdout)["frames"][1:]
            errors += [f["spin_deg"] - t for f, t in zip(frames, TURNS)]
            widths += [f["spin_uncertainty_deg"] for f in frames]
            methods += [f["spin_method"] for f in frames]
        covered = sum(abs(e) <= u for e, u in zip(errors, widths))
        counts = ", ".join(f"{m} {methods.count(m)}" for m in sorted(set(methods)))
        print(
            f"{w:>4}×{h:<4} {len(errors):>5} {max(abs(e) for e in errors):>9.4f} "
            f"{math.sqrt(sum(e * e for e in errors) / len(errors)):>9.4f} {sum(widths) / len(widths):>9.4f} "
            f"{100 * covered / len(errors):>7.0f}%  ({counts})"
        )


if __name__ == "__main__":
    main()
