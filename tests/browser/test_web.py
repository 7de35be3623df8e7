"""The recordings in a real browser: headless Chromium opens a shared study through a plain
static HTTP server, and watches `evolve --serve-web` while it runs and after it ends.

Each test reads the page's own state (the report's table, the viewer's console saying the
recording loaded, no crash) and a screenshot: the fitness curve's red (the recordings' "best"
colour) is drawn only once a recording is in the viewer, never on its loading screen or an error.
Without Chromium these tests are skipped, unless NEUROGEN_REQUIRE_BROWSER=1 (CI) makes that a
failure."""

import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
from cdp import Browser, find_chromium  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
# The fitness figure's best curve (scene::style::BEST_COLOR, 0xE6503C).
BEST_RED = (0xE6, 0x50, 0x3C)
# The champion's path in (c) (scene::style::TRAIL_COLOR, 0xFF963C): the last thing a run records.
TRAIL_ORANGE = (0xFF, 0x96, 0x3C)
# Enough pixels to be a drawn curve or path, not a stray anti-aliased edge.
CURVE_PIXELS = 150
SHOTS = ROOT / "target" / "tmp" / "browser"


def chromium():
    exe = find_chromium()
    if exe is None:
        if os.environ.get("NEUROGEN_REQUIRE_BROWSER") == "1":
            pytest.fail("no Chromium on PATH (Debian: apt-get install chromium; or set NEUROGEN_CHROMIUM)")
        pytest.skip("no Chromium on PATH: the browser tests need one (Debian: apt-get install chromium)")
    return exe


@pytest.fixture
def browser():
    b = Browser(chromium())
    yield b
    b.close()


def neurogen():
    path = Path(os.environ.get("NEUROGEN_BIN", ROOT / "target" / "release" / "neurogen"))
    assert path.is_file(), f"no program at {path}: build it (cargo build --release) or set NEUROGEN_BIN"
    return str(path)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_listening(port, proc, timeout=30):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, f"the server exited with {proc.returncode}"
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise AssertionError(f"nothing listens on port {port} after {timeout} s")


def curve_drawn(browser, name, colours=(BEST_RED,)):
    """A screenshot (kept under target/tmp/browser/NAME.png) with the fitness curve's red in it (and
    any other colours asked for)."""
    SHOTS.mkdir(parents=True, exist_ok=True)
    png = browser.screenshot(SHOTS / f"{name}.png")
    return all(browser.count_pixels(png, c) >= CURVE_PIXELS for c in colours)


def test_a_shared_reproduction_renders_through_a_static_server(tmp_path, browser):
    study = tmp_path / "reproduction"
    subprocess.run([neurogen(), "reproduce", "--out", str(study)], check=True, capture_output=True)
    shared = subprocess.run([neurogen(), "share", str(study)], capture_output=True, text=True)
    assert shared.returncode == 0, shared.stderr
    site = tmp_path / "reproduction-web"
    assert (site / "viewer" / "re_viewer_bg.wasm").stat().st_size > 10_000_000
    recordings = sorted(p.name for p in (site / "recordings").glob("*.rrd"))
    assert recordings == ["set1-env1.rrd", "set1-env2.rrd", "set1-env3.rrd", "set2-env1-modular.rrd"]
    # Any static server: Python's own, which knows nothing of neurogen.
    port = free_port()
    server = subprocess.Popen([sys.executable, "-m", "http.server", str(port), "--bind", "127.0.0.1",
                               "--directory", str(site)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        wait_listening(port, server)
        browser.goto(f"http://127.0.0.1:{port}/")
        browser.wait_for("the figures shown", lambda: browser.evaluate(
            "document.images.length > 0 && [...document.images].every(i => i.complete && i.naturalWidth > 0)"), 120)
        page = browser.evaluate("""({
            title: document.querySelector("header h1").textContent,
            rows: [...[...document.querySelectorAll("main table")].find(t => t.querySelector("th").textContent == "experiment")
                   .querySelectorAll("tbody tr td:first-child")].map(td => td.textContent),
            claims: document.querySelectorAll("main > ul > li").length,
            figures: [...document.images].filter(i => i.complete && i.naturalWidth > 0).length,
            buttons: [...document.querySelectorAll("#recordings button")].map(b => b.textContent),
            viewer: document.getElementById("viewer").src,
        })""")
        assert page["title"] == "Reproduction of Table 2"
        assert page["rows"] == ["set1-env1", "set1-env2", "set1-env3", "set2-env1-modular"]
        assert page["claims"] == 4, page  # the paper's claims, checked, before the table
        assert page["figures"] == 13, page  # the comparison and (a), (b), (c) of each experiment
        assert page["buttons"] == [r.removesuffix(".rrd") for r in recordings]
        # The viewer is handed the recording's absolute URL, and the dark theme its colours are for.
        assert f"url=http%3A%2F%2F127.0.0.1%3A{port}%2Frecordings%2Fset1-env1.rrd" in page["viewer"]
        assert "theme=dark" in page["viewer"]
        # The page is dark too, and at 1280 px its table shows the tested champion's columns
        # without a sideways scroll.
        browser.send("Emulation.setDeviceMetricsOverride",
                     {"width": 1280, "height": 800, "deviceScaleFactor": 1, "mobile": False}, session=browser.session)
        fit = browser.evaluate("""(() => {
            const table = [...document.querySelectorAll("main table")].find(t => t.querySelector("th").textContent == "experiment");
            const box = table.getBoundingClientRect();
            const heads = [...table.querySelectorAll("th")];
            const right = name => heads.find(h => h.textContent.startsWith(name)).getBoundingClientRect().right;
            return { table: box.right, tested: right("tested"), killed: right("killed"),
                     scrolls: table.scrollWidth > table.clientWidth,
                     background: getComputedStyle(document.body).backgroundColor };
        })()""")
        assert fit["tested"] <= fit["table"] and fit["killed"] <= fit["table"] and not fit["scrolls"], fit
        channels = [int(c) for c in re.findall(r"\d+", fit["background"])[:3]]
        assert max(channels) < 60, fit
        browser.send("Emulation.setDeviceMetricsOverride",
                     {"width": 1600, "height": 1000, "deviceScaleFactor": 1, "mobile": False}, session=browser.session)
        browser.wait_for("the recording loaded in the viewer",
                         lambda: any("set1-env1.rrd has finished" in line for line in browser.console), 180)
        browser.evaluate("document.getElementById('viewer').scrollIntoView()")
        browser.wait_for("the fitness curve drawn", lambda: curve_drawn(browser, "share"), 60)
        assert not any("Rerun has crashed" in line for line in browser.console)
    finally:
        server.terminate()
        server.wait(10)


def evolve_served(tmp_path, generations, population):
    web, grpc = free_port(), free_port()
    proc = subprocess.Popen(
        [neurogen(), "evolve", "--generations", str(generations), "--population", str(population),
         "--out", str(tmp_path / "run"),
         "--save", str(tmp_path / "run.rrd"), "--serve-web", "--web-port", str(web), "--grpc-port", str(grpc)],
        stderr=subprocess.PIPE, text=True)
    lines = []
    for line in proc.stderr:
        lines.append(line)
        found = re.search(r"watch in a browser: (\S+)", line)
        if found:
            return proc, found.group(1), lines
    raise AssertionError("evolve --serve-web printed no URL:\n" + "".join(lines))


def stop(proc):
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err


def test_serve_web_shows_evolve_while_it_runs(tmp_path, browser):
    # About ten generations a second on two cores: minutes of run, a pace a viewer keeps up with.
    proc, url, _ = evolve_served(tmp_path, generations=3000, population=5000)
    try:
        browser.goto(url)
        browser.wait_for("the live fitness curve drawn", lambda: curve_drawn(browser, "serve-web-live"), 180)
        assert proc.poll() is None, "the run ended before the browser showed it"
    finally:
        code, err = stop(proc)
    # Still evolving when the browser showed it: Ctrl-C stopped it mid-run, its files whole.
    assert code == 130 and "interrupted after generation" in err, err


def test_a_browser_that_joins_after_the_run_gets_the_whole_recording(tmp_path, browser):
    proc, url, lines = evolve_served(tmp_path, generations=30, population=100)
    try:
        for line in proc.stderr:
            lines.append(line)
            if "still serving" in line:
                break
        assert proc.poll() is None, "".join(lines)
        browser.goto(url)
        # The recording's first data (the curve) and its last (the champion's path, logged at the end).
        browser.wait_for("the finished run's fitness curve and its champion's path drawn",
                         lambda: curve_drawn(browser, "serve-web-after", (BEST_RED, TRAIL_ORANGE)), 240)
    finally:
        code, err = stop(proc)
    assert code == 0, err
    assert (tmp_path / "run.rrd").stat().st_size > 0
