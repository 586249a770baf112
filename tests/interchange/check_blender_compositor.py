"""Check flyby's EXR and PNG frames against Blender (PyPI `bpy`, 4.2+ / 5.x).

Run with Blender's Python, after rendering the frame three ways (see docs/interchange.md):

    python tests/interchange/check_blender_compositor.py FRAME.exr STANDARD.png AGX.png R,G,B

It loads the EXR into the compositor's Image node and checks that:
1. the node exposes every pass flyby writes (Combined and Alpha, depth,
   object, shadow, N, albedo, id);
2. Alpha Over of the beauty on the background colour (linear R,G,B), saved
   as 8-bit PNG through the Standard view, equals flyby's PNG to 1/255, and
   through the AgX view equals flyby's AgX PNG to 2/255;
3. the object composited over the shadowed background, saved by Blender as
   float EXR, equals that composite computed from the EXR's own channels,
   and the depth, normal and id passes read back equal the file's values:
   Blender reads each pass as flyby means it.
Exits 1 with the differences when a check fails.
"""
import sys
import tempfile

import bpy
import numpy as np

exr_path, png_standard, png_agx, background = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
background = [float(c) for c in background.split(",")]

PASSES = ["Combined", "Alpha", "depth", "object", "shadow", "N", "albedo", "id"]
failures = []

scene = bpy.context.scene
image = bpy.data.images.load(exr_path)
tree = bpy.data.node_groups.new("flyby", "CompositorNodeTree")
scene.compositing_node_group = tree
tree.interface.new_socket(name="Image", in_out="OUTPUT", socket_type="NodeSocketColor")
source = tree.nodes.new("CompositorNodeImage")
source.image = image
# A multilayer image has no size until its pixels are read; the PNG has one.
width, height = bpy.data.images.load(png_standard).size
outputs = {o.name: o for o in source.outputs}
missing = [p for p in PASSES if p not in outputs]
if missing:
    failures.append(f"the Image node lacks passes {missing}; it has {list(outputs)}")
    print("\n".join(failures))
    sys.exit(1)
print("Image node passes:", ", ".join(f"{o.name} ({o.type})" for o in source.outputs))

scene.render.resolution_x, scene.render.resolution_y = width, height
scene.render.resolution_percentage = 100
scene.render.engine = "BLENDER_WORKBENCH"
scene.render.dither_intensity = 0.0
scene.render.image_settings.file_format = "PNG"
scene.render.image_settings.color_mode = "RGB"
scene.render.image_settings.color_depth = "8"
scene.display_settings.display_device = "sRGB"
scene.view_settings.look = "None"
scene.view_settings.exposure = 0.0
scene.view_settings.gamma = 1.0
group_output = tree.nodes.new("NodeGroupOutput")


def rgb_node(color):
    node = tree.nodes.new("CompositorNodeRGB")
    node.outputs[0].default_value = (*color, 1.0)
    return node.outputs[0]


def render_to_png(socket, view):
    """The composite of `socket`, saved through `view` as 8-bit RGB."""
    for link in list(tree.links):
        if link.to_node == group_output:
            tree.links.remove(link)
    tree.links.new(socket, group_output.inputs[0])
    scene.view_settings.view_transform = view
    out = tempfile.mktemp(suffix=".png")
    scene.render.filepath = out
    bpy.ops.render.render(write_still=True)
    saved = bpy.data.images.load(out)
    pixels = np.array(saved.pixels[:]).reshape(height, width, saved.channels)[::-1, :, :3]
    return np.round(pixels * 255)


def png_pixels(path):
    img = bpy.data.images.load(path)
    img.colorspace_settings.name = "Non-Color"  # the code values as stored
    return np.round(np.array(img.pixels[:]).reshape(height, width, img.channels)[::-1, :, :3] * 255)


over = tree.nodes.new("CompositorNodeAlphaOver")
tree.links.new(rgb_node(background), over.inputs["Background"])
tree.links.new(outputs["Combined"], over.inputs["Foreground"])
for view, path, tolerance in [("Standard", png_standard, 1), ("AgX", png_agx, 2)]:
    diff = np.abs(render_to_png(over.outputs[0], view) - png_pixels(path))
    print(f"{view}: Blender's Alpha Over vs {path}: max {diff.max():.0f}/255, mean {diff.mean():.4f}/255")
    if diff.max() > tolerance:
        failures.append(f"{view}: differs from {path} by {diff.max():.0f}/255 (allowed {tolerance})")


def viewed(socket):
    """What Blender's compositor computes for `socket`: the composite saved
    as a float EXR (linear; no view transform), RGBA."""
    import OpenEXR  # noqa: PLC0415

    for link in list(tree.links):
        if link.to_node == group_output:
            tree.links.remove(link)
    tree.links.new(socket, group_output.inputs[0])
    settings = scene.render.image_settings
    settings.file_format, settings.color_mode, settings.color_depth = "OPEN_EXR", "RGBA", "32"
    out = tempfile.mktemp(suffix=".exr")
    scene.render.filepath = out
    bpy.ops.render.render(write_still=True)
    settings.file_format, settings.color_mode, settings.color_depth = "PNG", "RGB", "8"
    with OpenEXR.File(out, separate_channels=True) as f:
        channels = f.channels()
        return np.stack([channels[c].pixels.astype(np.float64) for c in "RGBA"], -1)


def channel(name):
    """A channel of the EXR as stored, read with Blender's own loader."""
    import OpenEXR  # noqa: PLC0415  (only when present: pip install OpenEXR)

    with OpenEXR.File(exr_path, separate_channels=True) as f:
        return f.channels()[name].pixels.astype(np.float64)


try:
    import OpenEXR  # noqa: F401
except ImportError:
    print("OpenEXR (PyPI) not installed: skipping the per-pass read-back")
    OpenEXR = None
if OpenEXR is not None:
    shadowed = tree.nodes.new("ShaderNodeMix")
    shadowed.data_type = "RGBA"
    shadowed.blend_type = "MULTIPLY"
    shadowed.inputs[0].default_value = 1.0
    tree.links.new(rgb_node(background), shadowed.inputs[6])
    tree.links.new(outputs["shadow"], shadowed.inputs[7])
    object_over = tree.nodes.new("CompositorNodeAlphaOver")
    tree.links.new(shadowed.outputs[2], object_over.inputs["Background"])
    tree.links.new(outputs["object"], object_over.inputs["Foreground"])
    got = viewed(object_over.outputs[0])[..., :3]
    a = channel("object.alpha")[..., None]
    obj = np.stack([channel(f"object.{c}") for c in "RGB"], -1)
    shadow = np.stack([channel(f"shadow.{c}") for c in "RGB"], -1)
    want = obj + (1 - a) * shadow * np.array(background)
    checks = [("object over the shadowed background", got, want)]
    checks.append(("depth", viewed(outputs["depth"])[..., 0], channel("depth.Z")))
    checks.append(("N", viewed(outputs["N"])[..., :3], np.stack([channel(f"N.{c}") for c in "XYZ"], -1)))
    checks.append(("id", viewed(outputs["id"])[..., 0], channel("id.V")))
    for name, got, want in checks:
        finite = np.isfinite(want)
        err = np.abs(got[finite] - want[finite]).max() if finite.any() else 0.0
        same_inf = np.array_equal(np.isfinite(got), finite)
        print(f"{name}: max |Blender − file| = {err:.3g}{'' if same_inf else ' (infinities differ)'}")
        if err > 1e-4 * max(1.0, np.abs(want[finite]).max()) or not same_inf:
            failures.append(f"{name}: Blender reads {err:.3g} off the file")

if failures:
    print("FAILED:\n" + "\n".join(failures))
    sys.exit(1)
print("all checks passed")
