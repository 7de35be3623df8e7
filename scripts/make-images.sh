#!/usr/bin/env bash
# Regenerates the docs' pictures in docs/images/: two Table 2 recordings (set1-env2, and the
# modular set2-env1-modular) as the real Rerun viewer shows them, and the report's figure (a) of
# set1-env2, the page `neurogen share` makes of the whole reproduction, and qd.toml's MAP-Elites
# recordings in env2 and in the maze (one replication each, which the viewer loads before it is
# photographed) and archive figure, and the README's robot log replayed, all made small.
#
#   scripts/make-images.sh            # RRD_SHOT=path/to/rrd-shot to use another renderer
#
# The viewer picture is rendered off-screen by rrd-shot (Rerun 0.36.3 under Xvfb: ../shared/tools);
# the page by headless Chromium (scripts/share-shot.py); the resizing uses Pillow, installed once
# into a virtual environment under ~/.cache.
set -euo pipefail
cd "$(dirname "$0")/.."
shot=${RRD_SHOT:-../shared/tools/rrd-shot}
venv=${NEUROGEN_IMAGES_VENV:-$HOME/.cache/neurogen-images}
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import PIL" 2>/dev/null; then
  python3 -m venv "$venv" && "$venv/bin/pip" install -q pillow
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cargo run --release -- reproduce --experiments set1-env2,set2-env1-modular --out "$tmp/reproduction" \
  --recordings "$tmp/recordings"
"$shot" "$tmp/recordings/set1-env2.rrd" "$tmp/viewer.png" 1600x1000
cargo run --release -- reproduce --out "$tmp/full"
cargo run --release -- share "$tmp/full" --out "$tmp/site"
port=8731
target/release/neurogen serve "$tmp/site" --port $port &
server=$!
trap 'kill $server 2>/dev/null; rm -rf "$tmp"' EXIT
"$venv/bin/python" scripts/share-shot.py "http://localhost:$port/" "$tmp/share.png" 1600x1700
"$shot" "$tmp/recordings/set2-env1-modular.rrd" "$tmp/modular.png" 1600x1000
cargo run --release -- reproduce --config assets/experiments/qd.toml --experiments me-env2-speed-clearance \
  --replications 1 --out "$tmp/qd"
"$shot" "$tmp/qd/recordings/me-env2-speed-clearance.rrd" "$tmp/qd.png" 1600x1000
cargo run --release -- reproduce --config assets/experiments/qd.toml --experiments me-maze-position \
  --replications 1 --out "$tmp/maze"
"$shot" "$tmp/maze/recordings/me-maze-position.rrd" "$tmp/maze.png" 1600x1000
cargo run --release -- replay --log assets/logs/noisy-avoider.csv --genome assets/genomes/avoider.json \
  --save "$tmp/robot-log.rrd"
"$shot" "$tmp/robot-log.rrd" "$tmp/robot-log.png" 1600x1000
"$venv/bin/python" - "$tmp" <<'PY'
import sys
from PIL import Image
tmp = sys.argv[1]
def small(src, dst, width, palette=True):
    im = Image.open(src).convert("RGB")
    im = im.resize((width, round(im.height * width / im.width)), Image.LANCZOS)
    # A palette of 256 colours keeps the viewer's dark UI and the plots' lines, at a third the size;
    # the light page's many shades need every colour.
    (im.quantize(256) if palette else im).save(dst, optimize=True)
small(f"{tmp}/viewer.png", "docs/images/table2-recording.png", 1200)
small(f"{tmp}/modular.png", "docs/images/table2-modular.png", 1200)
small(f"{tmp}/reproduction/figures/set1-env2-a-fitness.png", "docs/images/table2-fitness.png", 600)
small(f"{tmp}/share.png", "docs/images/share-page.png", 1200, palette=False)
small(f"{tmp}/qd.png", "docs/images/qd-recording.png", 1200)
small(f"{tmp}/qd/figures/me-env2-speed-clearance-d-archive.png", "docs/images/qd-archive.png", 600, palette=False)
small(f"{tmp}/maze.png", "docs/images/qd-maze-recording.png", 1200)
small(f"{tmp}/robot-log.png", "docs/images/robot-log.png", 1200)
PY
ls -l docs/images
