"""A small Chrome DevTools Protocol client for the browser tests: Chromium headless, driven over
`--remote-debugging-pipe` (commands on fd 3, replies and events on fd 4, each JSON message ended
by a NUL byte), so that no port, no websocket library and no browser download is needed."""

import base64
import json
import os
import queue
import shutil
import subprocess
import tempfile
import threading
import time

# Software WebGL (SwiftShader): the viewer renders on a machine without a GPU.
FLAGS = [
    "--headless=new", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
    "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-quic", "--remote-debugging-pipe",
]


def find_chromium():
    """Chromium's program: NEUROGEN_CHROMIUM, or Debian's `chromium` (or another name) on PATH."""
    named = os.environ.get("NEUROGEN_CHROMIUM")
    if named:
        return named
    for name in ["chromium", "chromium-browser", "google-chrome", "google-chrome-stable"]:
        found = shutil.which(name)
        if found:
            return found
    return None


class Browser:
    """One headless Chromium and one page in it, at `size` CSS pixels."""

    def __init__(self, exe, size=(1600, 1000)):
        self.profile = tempfile.mkdtemp(prefix="neurogen-chromium-")
        to_child, self._to_child_w = os.pipe()
        self._from_child_r, from_child = os.pipe()

        def pipes_as_3_and_4():
            os.dup2(to_child, 3)
            os.dup2(from_child, 4)

        args = [exe, *FLAGS, f"--window-size={size[0]},{size[1]}", f"--user-data-dir={self.profile}", "about:blank"]
        self.proc = subprocess.Popen(args, preexec_fn=pipes_as_3_and_4, pass_fds=(3, 4),
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_child)
        os.close(from_child)
        self._next_id = 0
        self._replies = {}
        self._cv = threading.Condition()
        self.console = []  # every console message and exception text, in order
        threading.Thread(target=self._read, daemon=True).start()
        # A blank page of its own decodes screenshots: the viewer's page may be too busy to answer.
        self.scratch = self._page()
        self.session = self._page()
        for domain in ["Runtime", "Page"]:
            self.send(f"{domain}.enable", session=self.session)
        # The page in front: a page behind gets no animation frames, and the viewer never draws.
        self.send("Page.bringToFront", session=self.session)
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": size[0], "height": size[1], "deviceScaleFactor": 1, "mobile": False}, session=self.session)

    def _page(self):
        target = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        return self.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]

    def _read(self):
        buffer = b""
        while True:
            chunk = os.read(self._from_child_r, 1 << 16)
            if not chunk:
                return
            buffer += chunk
            while b"\0" in buffer:
                raw, buffer = buffer.split(b"\0", 1)
                message = json.loads(raw)
                with self._cv:
                    if "id" in message:
                        self._replies[message["id"]] = message
                    elif message.get("method") == "Runtime.consoleAPICalled":
                        args = message["params"].get("args", [])
                        self.console.append(" ".join(str(a.get("value", a.get("description", ""))) for a in args))
                    elif message.get("method") == "Runtime.exceptionThrown":
                        self.console.append("exception: " + json.dumps(message["params"]["exceptionDetails"]))
                    self._cv.notify_all()

    def send(self, method, params=None, session=None, timeout=60):
        with self._cv:
            self._next_id += 1
            mid = self._next_id
        message = {"id": mid, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._to_child_w, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        with self._cv:
            while mid not in self._replies:
                left = deadline - time.monotonic()
                if left <= 0 or self.proc.poll() is not None:
                    raise TimeoutError(f"Chromium did not answer {method}")
                self._cv.wait(min(left, 1.0))
            reply = self._replies.pop(mid)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return reply["result"]

    def goto(self, url, timeout=120):
        """Opens `url` and waits until its document is parsed (a screenshot mid-navigation has no page
        to take); not for its frames' files, such as the viewer's WebAssembly."""
        self.send("Page.navigate", {"url": url}, session=self.session)

        def loaded():
            try:
                return self.evaluate("document.readyState") != "loading" and self.evaluate("location.href") != "about:blank"
            except RuntimeError:
                return False

        self.wait_for(f"{url} loaded", loaded, timeout)

    def evaluate(self, expression, session=None):
        """The value of a JavaScript expression in the page (awaited if a promise)."""
        result = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                                "awaitPromise": True}, session=session or self.session)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def screenshot(self, path=None):
        """The page as PNG bytes (also written to `path`)."""
        png = base64.b64decode(self.send("Page.captureScreenshot", {"format": "png"}, session=self.session)["data"])
        if path:
            with open(path, "wb") as f:
                f.write(png)
        return png

    def count_pixels(self, png, rgb, tolerance=40):
        """How many pixels of a PNG are within `tolerance` of `rgb` in every channel (decoded by the
        browser itself, so the tests need no image library)."""
        data = base64.b64encode(png).decode()
        r, g, b = rgb
        return self.evaluate(f"""(async () => {{
            const image = await createImageBitmap(await (await fetch("data:image/png;base64,{data}")).blob());
            const canvas = new OffscreenCanvas(image.width, image.height);
            const ctx = canvas.getContext("2d");
            ctx.drawImage(image, 0, 0);
            const px = ctx.getImageData(0, 0, image.width, image.height).data;
            let n = 0;
            for (let i = 0; i < px.length; i += 4)
                if (Math.abs(px[i] - {r}) <= {tolerance} && Math.abs(px[i + 1] - {g}) <= {tolerance}
                    && Math.abs(px[i + 2] - {b}) <= {tolerance}) n++;
            return n;
        }})()""", session=self.scratch)

    def wait_for(self, what, check, timeout):
        """Polls `check()` until it is true; fails naming `what` and the console's last lines."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = check()
            if value:
                return value
            time.sleep(1)
        tail = "\n".join(line[:300] for line in self.console[-15:])
        raise AssertionError(f"after {timeout} s, still not {what}; the page's console ended with:\n{tail}")

    def close(self):
        try:
            self.send("Browser.close", timeout=5)
        except (TimeoutError, RuntimeError, OSError):
            pass
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        shutil.rmtree(self.profile, ignore_errors=True)
