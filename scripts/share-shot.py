"""A screenshot of a page `neurogen share` wrote, once its first recording is drawn in the
viewer: headless Chromium (the browser tests' driver, tests/browser/cdp.py).

    python3 scripts/share-shot.py URL OUT.png [WIDTHxHEIGHT]
"""

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "browser"))
from cdp import Browser, find_chromium  # noqa: E402

url, out = sys.argv[1], sys.argv[2]
width, height = (int(v) for v in (sys.argv[3] if len(sys.argv) > 3 else "1600x1000").split("x"))
exe = find_chromium()
if exe is None:
    sys.exit("share-shot: no Chromium on PATH (Debian: apt-get install chromium)")
browser = Browser(exe, size=(width, height))
try:
    browser.goto(url)
    browser.wait_for("the recording loaded", lambda: any("has finished" in line for line in browser.console), 180)
    time.sleep(5)  # the viewer's first frames after the data
    browser.screenshot(out)
finally:
    browser.close()
