"""The fragments on the deformed casing, each coloured by its fragment id (like
the paper's Fig. 8), rendered by ParaView from fragfind's XDMF file.

  pvpython render_fragments.py FRAGMENTS.xdmf OUT.png

Debian's ParaView renders through X only (pvpython --force-offscreen-rendering
aborts without a display), so this script starts its own virtual X server
(Xvfb, from Debian's xvfb, which scripts/setup installs) and stops it at the
end. It does not use xvfb-run: that script's wait for the server to be ready
failed now and then (about one start in six, "bad X server connection"); here
Xvfb's -displayfd says when the server is ready, and -noreset keeps it from
resetting between ParaView's connections. Elements that are in no
fragment (converted, broken, not debris: fragment < 0) are left out; the
debris particles (FRAGMENTS_particles.xdmf beside, when there are any) are
drawn as small grey points. The
picture is written under a temporary name and renamed; its PNG text chunks
record what it was made from (program, input and its SHA-256, date)."""
import atexit
import datetime
import hashlib
import os
import shutil
import struct
import subprocess
import sys
import zlib


def die_with_parent():
    """In the child: ends with this process, even when it aborts (prctl PR_SET_PDEATHSIG, SIGTERM)."""
    import ctypes
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, 15)


def start_xvfb():
    """A virtual X server for this process: DISPLAY set once it accepts connections."""
    if not shutil.which("Xvfb"):
        if os.environ.get("DISPLAY"):
            return
        sys.exit("render_fragments: Xvfb not found (Debian's xvfb; scripts/setup installs it) and no DISPLAY")
    r, w = os.pipe()
    # -noreset: the server stays up between ParaView's connections (a reset there refused the next one).
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "1280x1024x24", "-nolisten", "tcp",
                             "-noreset"], pass_fds=[w], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            preexec_fn=die_with_parent)
    os.close(w)
    number = b""
    while not number.endswith(b"\n"):
        chunk = os.read(r, 16)
        if not chunk:
            sys.exit("render_fragments: Xvfb did not start")
        number += chunk
    os.close(r)
    os.environ["DISPLAY"] = ":" + number.decode().strip()
    atexit.register(lambda: (xvfb.terminate(), xvfb.wait()))


start_xvfb()
from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetColorTransferFunction, GetScalarBar,  # noqa: E402
                             Render, SaveScreenshot, Show, Threshold, XDMFReader)

xdmf, out = sys.argv[1:3]
reader = XDMFReader(FileNames=[xdmf])
reader.UpdatePipeline()
lo, hi = reader.CellData["fragment"].GetRange()
pieces = Threshold(Input=reader, Scalars=["CELLS", "fragment"])
pieces.LowerThreshold, pieces.UpperThreshold = 0, max(hi, 0)
view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [1200, 900]
view.OrientationAxesVisibility = 0
if hasattr(view, "UseColorPaletteForBackground"):
    view.UseColorPaletteForBackground = 0
view.Background = [1, 1, 1]
shown = Show(pieces, view)
ColorBy(shown, ("CELLS", "fragment"))
lut = GetColorTransferFunction("fragment")
lut.ApplyPreset("Rainbow Uniform", True)  # neighbouring ids in contrasting colours
lut.RescaleTransferFunction(0, max(hi, 1))
lut.NumberOfTableValues = int(max(hi, 1)) + 1
shown.SetScalarBarVisibility(view, True)
bar = GetScalarBar(lut, view)
bar.Title, bar.ComponentTitle = "fragment id", ""
bar.TitleColor = bar.LabelColor = [0, 0, 0]
shown.EdgeColor = [0.2, 0.2, 0.2]
shown.SetRepresentationType("Surface With Edges")
# The debris particles beside (fragfind's NAME_particles.xdmf), as small grey points: the rest of the casing.
particles = xdmf[: -len(".xdmf")] + "_particles.xdmf" if xdmf.endswith(".xdmf") else ""
if particles and os.path.exists(particles):
    dots = Show(XDMFReader(FileNames=[particles]), view)
    ColorBy(dots, None)
    dots.SetRepresentationType("Points")
    dots.AmbientColor = dots.DiffuseColor = [0.55, 0.55, 0.55]
    dots.PointSize = 3
# Seen from outside the casing, obliquely, the cylinder's axis (z) upright: from the
# direction of the middle of the modelled sector (the mean of the nodes' azimuths).
pieces.UpdatePipeline()
b = pieces.GetDataInformation().GetBounds()
cx, cy, cz = (b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2
size = max(b[1] - b[0], b[3] - b[2], b[5] - b[4])
r = (cx * cx + cy * cy) ** 0.5
ux, uy = (cx / r, cy / r) if r > 1e-3 * size else (1.0, 0.0)
view.CameraFocalPoint = [cx, cy, cz]
view.CameraPosition = [cx + 3 * size * (ux - 0.5 * uy), cy + 3 * size * (uy + 0.5 * ux), cz + 1.2 * size]
view.CameraViewUp = [0, 0, 1]
view.ResetCamera(False)
Render(view)
tmp = f"{out}.tmp.{os.getpid()}.png"  # ParaView picks the format by the extension
SaveScreenshot(tmp, view, ImageResolution=[1200, 900])

# Provenance in tEXt chunks after IHDR.
with open(tmp, "rb") as f:
    png = f.read()
assert png[:8] == b"\x89PNG\r\n\x1a\n", "ParaView wrote no PNG"
h5 = None
for line in open(xdmf):
    if "Format=\"HDF\">" in line:
        h5 = os.path.join(os.path.dirname(xdmf), line.split(">")[1].split(":")[0])
        break
text = {"Software": "fragsim pipelines/render_fragments.py (ParaView pvpython)",
        "Source": f"{xdmf}" + (f" ({h5}, sha256 {hashlib.sha256(open(h5, 'rb').read()).hexdigest()})" if h5 else ""),
        "Creation Time": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "Comment": f"fragments coloured by fragment id 0..{int(hi)}; elements in no fragment left out"}
chunks = b""
for k, v in text.items():
    data = k.encode("latin-1") + b"\0" + v.encode("latin-1", "replace")
    chunks += struct.pack(">I", len(data)) + b"tEXt" + data + struct.pack(">I", zlib.crc32(b"tEXt" + data))
ihdr_end = 8 + 8 + struct.unpack(">I", png[8:12])[0] + 4
with open(tmp, "wb") as f:
    f.write(png[:ihdr_end] + chunks + png[ihdr_end:])
os.replace(tmp, out)
print(f"render_fragments: wrote {out} ({int(hi) + 1} fragments)")
