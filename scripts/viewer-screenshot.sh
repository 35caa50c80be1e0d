#!/usr/bin/env bash
# Build the live viewer, let it fly a scenario under Xvfb (no GPU: Mesa's lavapipe renders Vulkan
# on the CPU), write a screenshot and check that it is not blank: the right size, many colours,
# the text panel on the left (light text on the clear colour), and on the right a map with
# structure, in the colours of the ln P layer.
#
#   scripts/viewer-screenshot.sh [SCENARIO] [STEPS] [OUT.png]   (defaults: paper 600 target/viewer.png)
#   scripts/viewer-screenshot.sh --check FILE.png                 (only the check)
#
# Needs Debian's xvfb and mesa-vulkan-drivers (apt-get install xvfb mesa-vulkan-drivers) and
# python3. bevy 0.20.1 declares rust-version 1.97.1; it builds on 1.95 with --ignore-rust-version.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ${1:-} == --check ]]; then
    out=${2:?usage: $0 --check FILE.png}
else
    scenario=${1:-paper}
    steps=${2:-600}
    out=${3:-target/viewer.png}
    for tool in xvfb-run python3; do
        command -v "$tool" >/dev/null || {
            echo "$tool is required: apt-get install xvfb mesa-vulkan-drivers python3" >&2
            exit 1
        }
    done
    cargo build --release --example viewer --features viewer --ignore-rust-version
    rm -f "$out"
    mkdir -p "$(dirname "$out")"
    # -a: a free display number; the screen matches the viewer's 1280 x 800 window.
    xvfb-run -a -s "-screen 0 1280x800x24" \
        timeout 600 target/release/examples/viewer "$scenario" --screenshot "$out" --after "$steps"
fi
python3 - "$out" <<'PY'
import struct, sys, zlib

path = sys.argv[1]
data = open(path, "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
pos, chunks = 8, {}
idat = b""
while pos < len(data):
    (n,) = struct.unpack(">I", data[pos:pos + 4])
    kind = data[pos + 4:pos + 8]
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IDAT":
        idat += body
    else:
        chunks[kind] = body
    pos += 12 + n
w, h, depth, ctype = struct.unpack(">IIBB", chunks[b"IHDR"][:10])
assert depth == 8 and ctype in (2, 3, 6), f"unexpected PNG format: depth {depth}, colour type {ctype}"
bpp = {2: 3, 3: 1, 6: 4}[ctype]
raw = zlib.decompress(idat)
stride = w * bpp
rows, prev, i = [], bytearray(stride), 0
for _ in range(h):
    f = raw[i]
    line = bytearray(raw[i + 1:i + 1 + stride])
    i += 1 + stride
    for x in range(stride):
        a = line[x - bpp] if x >= bpp else 0
        b = prev[x]
        c = prev[x - bpp] if x >= bpp else 0
        if f == 1:
            line[x] = (line[x] + a) & 255
        elif f == 2:
            line[x] = (line[x] + b) & 255
        elif f == 3:
            line[x] = (line[x] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    rows.append(bytes(line))
    prev = line

palette = chunks.get(b"PLTE", b"")

def pixels(x0, x1):
    for row in rows:
        for x in range(x0, x1):
            if ctype == 3:
                yield palette[3 * row[x]:3 * row[x] + 3]
            else:
                yield row[x * bpp:x * bpp + 3]

problems = []
if (w, h) != (1280, 800):
    problems.append(f"size {w} x {h}, expected 1280 x 800")
colours = set(pixels(0, w))
if len(colours) < 200:
    problems.append(f"only {len(colours)} distinct colours")
def near(p, c, tol=8):
    return all(abs(a - b) <= tol for a, b in zip(p, c))

# The panel (left third): mostly the clear colour (0.08, 0.08, 0.1), with light text.
panel = list(pixels(0, w // 3))
light = sum(1 for p in panel if min(p) > 180)
clear = sum(1 for p in panel if near(p, (20, 20, 26)))
if not 0.005 < light / len(panel) < 0.3:
    problems.append(f"panel: {100 * light / len(panel):.2f} % light pixels (text expected)")
if clear / len(panel) < 0.6:
    problems.append(f"panel: {100 * clear / len(panel):.1f} % background (the clear colour expected)")
# The map (right part): many colours and a spread of brightness.
mapped = list(pixels(w // 2, w))
lum = [sum(p) / 3 for p in mapped]
mean = sum(lum) / len(lum)
sd = (sum((l - mean) ** 2 for l in lum) / len(lum)) ** 0.5
map_colours = len(set(mapped))
if map_colours < 100 or sd < 10:
    problems.append(f"map: {map_colours} colours, luminance sd {sd:.1f} (a drawn map expected)")
# The ln P layer's darkest colour (unlikely cells) and the no-fly zones' grey.
unlikely = sum(1 for p in mapped if near(p, (38, 20, 70)))
if unlikely / len(mapped) < 0.05:
    problems.append(f"map: {100 * unlikely / len(mapped):.1f} % of the ln P layer's darkest colour")
print(f"{path}: {w} x {h}, {len(colours)} colours; panel {100 * light / len(panel):.1f} % text "
      f"and {100 * clear / len(panel):.0f} % background pixels; map {map_colours} colours, "
      f"luminance mean {mean:.0f} sd {sd:.1f}, {100 * unlikely / len(mapped):.0f} % unlikely cells")
if problems:
    print("blank or broken screenshot: " + "; ".join(problems), file=sys.stderr)
    sys.exit(1)
print("screenshot looks drawn")
PY
