"""Start-up of the `microsculpt` executable (issue 22, item 3): the libraries a call maps.

OpenImageIO and the ~250 libraries behind it are loaded only when a JPEG is written or a
file of a format other than PNG and OpenEXR is read (core/util/src/oiio_plugin.h; PNG is
written by util/png.h and read through stb_image, OpenEXR read and written through OpenEXR).
The dynamic loader itself reports what it maps (LD_DEBUG=files: a `file=NAME [..];  needed
by` or `dynamically loaded by` line per library, dlopen'ed ones included), so these tests
count libraries in that report: none of the image stack for `--version`, for `info` of a
textured scene, for a PNG render of the demo scene and for a render lit by an EXR
environment; the whole plugin for a JPEG render and a Radiance .hdr environment (the
formats left on OpenImageIO, and the control that shows the report is read correctly)."""

import os
import re
import struct
import subprocess
import zlib

from gltf_fixtures import quad_arrays, write_gltf

# Libraries that only OpenImageIO brings (its own two and the image/video codecs and
# colour libraries of its Debian build). libstb (tinygltf's decoder) and OpenEXR (the EXR
# writer) are linked on purpose and are not in this list.
IMAGE_STACK = re.compile(
    r"^lib(OpenImageIO|OpenImageIO_Util|png16|jpeg|tiff|webp|heif|raw_r|openjp2|gif|"
    r"OpenColorIO|openvdb|avcodec|avformat|opencv_\w+|dcm\w+|jxl)\b"
)
# What the executable itself links today is about 25 libraries (Embree, TBB, tinygltf +
# stb, OpenEXR, cpp-httplib + OpenSSL, the C++ runtime); OpenImageIO's tree is ~250.
MAX_LIBRARIES = 40


def mapped_libraries(cmd, cwd):
    """The base names of the shared libraries the dynamic loader maps for `cmd`."""
    env = dict(os.environ, LD_DEBUG="files")
    run = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    names = set()
    for line in run.stderr.splitlines():
        m = re.search(r"\bfile=(\S+) \[\d+\];\s+(needed|dynamically loaded) by", line)
        if m:
            names.add(os.path.basename(m.group(1)))
    return names, run.stdout


def image_stack(names):
    return sorted(n for n in names if IMAGE_STACK.match(n))


def png_bytes(width, height, rgb):
    """A plain 8-bit RGB PNG (filter 0 on every row)."""

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    raw = b"".join(b"\0" + bytes(rgb) * width for _ in range(height))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", ihdr)
        + chunk(b"IDAT", zlib.compress(raw))
        + chunk(b"IEND", b"")
    )


def textured_quad(tmp_path):
    (tmp_path / "base.png").write_bytes(png_bytes(4, 4, (200, 120, 40)))
    material = {
        "name": "painted",
        "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "roughnessFactor": 0.5},
    }
    images = {"images": [{"uri": "base.png"}], "textures": [{"source": 0}]}
    return write_gltf(tmp_path / "quad.gltf", *quad_arrays(), material=material, images=images)


def test_version_maps_no_image_library(exe, tmp_path):
    names, out = mapped_libraries([exe, "--version"], tmp_path)
    assert out.startswith("microsculpt "), out
    assert image_stack(names) == []
    assert len(names) <= MAX_LIBRARIES, sorted(names)


def test_info_of_a_textured_scene_does_not_load_openimageio(exe, tmp_path):
    scene = textured_quad(tmp_path)
    names, out = mapped_libraries([exe, "info", str(scene)], tmp_path)
    # The texture was decoded (through tinygltf's stb_image), not skipped.
    assert "textures 1" in out, out
    assert "libstb.so.0" in names
    assert image_stack(names) == []
    assert len(names) <= MAX_LIBRARIES, sorted(names)


def render_cmd(exe, scene, out, *extra):
    return [exe, "render", str(scene), "-o", str(out), "--res", "8x8", "--spp", "1", *extra]


def demo_scene(exe, tmp_path):
    scene = tmp_path / "demo" / "demo.gltf"
    demo = [exe, "demo", "--scene-dir", str(scene.parent), "-o", str(tmp_path / "demo_out")]
    subprocess.run(demo + ["--spp", "1", "--res", "8x8"], check=True, capture_output=True)
    return scene


def test_png_render_of_the_demo_maps_no_image_library(exe, tmp_path):
    out_png = tmp_path / "r.png"
    names, _ = mapped_libraries(render_cmd(exe, demo_scene(exe, tmp_path), out_png), tmp_path)
    assert "libmicrosculpt_oiio.so" not in names
    assert image_stack(names) == []
    assert len(names) <= MAX_LIBRARIES, sorted(names)
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_exr_environment_read_maps_no_image_library(exe, tmp_path):
    # An EXR written by the renderer itself becomes the environment of the next render.
    scene = textured_quad(tmp_path)
    env = tmp_path / "env.exr"
    subprocess.run(render_cmd(exe, scene, env), check=True, capture_output=True)
    out_exr = tmp_path / "lit.exr"
    names, _ = mapped_libraries(render_cmd(exe, scene, out_exr, "--env", str(env)), tmp_path)
    assert "libmicrosculpt_oiio.so" not in names
    assert image_stack(names) == []
    assert out_exr.stat().st_size > 0


def test_formats_left_on_openimageio_load_the_plugin_on_demand(exe, tmp_path):
    # The control: the same report does show OpenImageIO for a JPEG written and for a
    # Radiance .hdr environment read.
    scene = textured_quad(tmp_path)
    out_jpg = tmp_path / "r.jpg"
    names, _ = mapped_libraries(render_cmd(exe, scene, out_jpg), tmp_path)
    assert "libmicrosculpt_oiio.so" in names
    assert any(n.startswith("libOpenImageIO.so") for n in names)
    assert len(image_stack(names)) >= 10
    assert out_jpg.read_bytes()[:2] == b"\xff\xd8"
    hdr = tmp_path / "env.hdr"
    hdr.write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 4\n" + b"\x80\x80\x80\x81" * 8)
    names, _ = mapped_libraries(
        render_cmd(exe, scene, tmp_path / "h.exr", "--env", str(hdr)), tmp_path
    )
    assert "libmicrosculpt_oiio.so" in names


def test_a_plugin_that_cannot_be_loaded_is_one_clear_error(exe, tmp_path):
    # MICROSCULPT_OIIO_PLUGIN names the plugin explicitly (the only place then looked at).
    scene = textured_quad(tmp_path)
    out_jpg = tmp_path / "r.jpg"  # JPEG: still written through the plugin
    cmd = render_cmd(exe, scene, out_jpg)
    missing = tmp_path / "gone.so"
    not_a_library = tmp_path / "text.so"
    not_a_library.write_text("not an ELF file\n")
    for plugin, why in (
        (missing, f"libmicrosculpt_oiio.so was not found (looked for {missing})"),
        (not_a_library, f"cannot load {not_a_library}: "),
    ):
        env = dict(os.environ, MICROSCULPT_OIIO_PLUGIN=str(plugin))
        r = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True)
        assert r.returncode == 1, r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1, r.stderr
        assert lines[0].startswith(f"microsculpt: {out_jpg}: cannot write image: "), lines[0]
        assert why in lines[0], lines[0]
        assert not out_jpg.exists()
        leftovers = [p.name for p in tmp_path.iterdir() if p.name.startswith(".r.")]
        assert leftovers == []
