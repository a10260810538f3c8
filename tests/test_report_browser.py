"""``report.html`` in a real browser: Debian's headless chromium opens the page offline, the
DevTools protocol reports every image decoded (``naturalWidth``) and no request leaving the
file, and a full-page screenshot shows the figures (many colours, each set's colour).

The DevTools client is the standard library only: a minimal websocket over ``socket``.
Skipped, with the reason, only when no chromium is installed.
"""

from __future__ import annotations

import base64
import io
import json
import os
import shutil
import socket
import struct
import subprocess
import time
import urllib.request

import numpy as np
import pytest

from wrenchplan.palette import COLOURS

from test_report import tiny_report_dir

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-default-apps", "--disable-extensions", "--mute-audio", "--hide-scrollbars")


class DevTools:
    """Just enough of a websocket client (RFC 6455, text frames) for the DevTools protocol."""

    def __init__(self, ws_url: str, timeout: float = 30.0) -> None:
        rest = ws_url.split("://", 1)[1]
        hostport, path = rest.split("/", 1)
        host, port = hostport.split(":")
        self.sock = socket.create_connection((host, int(port)), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET /{path} HTTP/1.1\r\nHost: {hostport}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                           f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
        head = b""
        while b"\r\n\r\n" not in head:
            head += self.sock.recv(1)
        assert b" 101 " in head.split(b"\r\n")[0], head
        self.next_id = 0
        self.events = []

    def _recv_exact(self, n: int) -> bytes:
        buf = b""
        while len(buf) < n:
            chunk = self.sock.recv(n - len(buf))
            if not chunk:
                raise ConnectionError("DevTools connection closed")
            buf += chunk
        return buf

    def _recv_message(self) -> dict:
        data = b""
        while True:
            b0, b1 = self._recv_exact(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._recv_exact(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._recv_exact(8))[0]
            mask = self._recv_exact(4) if b1 & 0x80 else None
            payload = self._recv_exact(n)
            if mask:
                payload = bytes(c ^ mask[i % 4] for i, c in enumerate(payload))
            if b0 & 0x0F in (0x9, 0xA):  # ping/pong: ignore
                continue
            data += payload
            if b0 & 0x80:
                return json.loads(data)

    def call(self, method: str, **params) -> dict:
        self.next_id += 1
        payload = json.dumps({"id": self.next_id, "method": method, "params": params}).encode()
        header = bytes([0x81])
        n = len(payload)
        header += bytes([0x80 | n]) if n < 126 else (bytes([0x80 | 126]) + struct.pack(">H", n) if n < 65536
                                                     else bytes([0x80 | 127]) + struct.pack(">Q", n))
        mask = os.urandom(4)
        self.sock.sendall(header + mask + bytes(c ^ mask[i % 4] for i, c in enumerate(payload)))
        while True:
            msg = self._recv_message()
            if msg.get("id") == self.next_id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def wait_event(self, method: str, timeout: float = 30.0) -> dict:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for e in self.events:
                if e.get("method") == method:
                    return e
            self.events.append(self._recv_message())
        raise TimeoutError(method)


@pytest.fixture
def browser(tmp_path):
    exe = next((shutil.which(b) for b in BROWSERS if shutil.which(b)), None)
    if exe is None:
        pytest.skip("no chromium on PATH (CI installs Debian's: apt-get install -y chromium)")
    profile = tmp_path / "profile"
    profile.mkdir()
    proc = subprocess.Popen([exe, *FLAGS, f"--user-data-dir={profile}", "--remote-debugging-port=0",
                             "--window-size=1200,900", "about:blank"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        port_file = profile / "DevToolsActivePort"
        end = time.monotonic() + 30
        while not (port_file.is_file() and port_file.read_text().strip()):
            if proc.poll() is not None or time.monotonic() > end:
                pytest.fail(f"chromium did not start: {proc.stderr.read().decode(errors='replace')[-2000:]}")
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as resp:
            pages = [t for t in json.load(resp) if t.get("type") == "page"]
        yield DevTools(pages[0]["webSocketDebuggerUrl"])
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


def _colour_present(img: np.ndarray, rgb, tol: int = 6, min_pixels: int = 30) -> bool:
    """At least ``min_pixels`` pixels within ``tol`` of ``rgb`` (``img``: int16 ``(H, W, 3)``)."""
    near = np.abs(img[:, :, 0] - rgb[0]) <= tol
    for k in (1, 2):
        near &= np.abs(img[:, :, k] - rgb[k]) <= tol
    return int(near.sum()) >= min_pixels


def test_report_renders_in_chromium(browser, tmp_path_factory):
    from PIL import Image

    _, out, _ = tiny_report_dir(tmp_path_factory)
    page = (out / "report.html").resolve()
    n_figures = (out / "report.md").read_text().count("](figures/") - (out / "report.md").read_text().count(".svg)")
    browser.call("Network.enable")
    browser.call("Page.enable")
    browser.call("Page.navigate", url=page.as_uri())
    browser.wait_event("Page.loadEventFired")
    state = browser.call("Runtime.evaluate", returnByValue=True, expression=(
        "JSON.stringify({images: Array.from(document.images).map(i => [i.id, i.complete, i.naturalWidth, i.naturalHeight]),"
        " tables: document.querySelectorAll('table').length, title: document.title,"
        " verdict: (() => { const v = document.getElementById('verdict'); const h = document.querySelector('h2');"
        "   return v ? [v.innerText, v.getBoundingClientRect().bottom, h.getBoundingClientRect().top,"
        "               getComputedStyle(v).borderTopColor] : null; })(),"
        " height: document.documentElement.scrollHeight})"))
    info = json.loads(state["result"]["value"])
    assert info["title"].startswith("wrenchplan report")
    assert len(info["images"]) == n_figures >= 11
    broken = [i for i in info["images"] if not i[1] or i[2] == 0 or i[3] == 0]
    assert not broken, f"images not decoded: {broken}"
    assert info["tables"] >= 8
    text, bottom, first_h2, border = info["verdict"]  # the banner is rendered above the first section
    assert text.startswith("VERDICT: FAILS-SIMULATION") and bottom <= first_h2 and border == "rgb(198, 40, 40)"
    urls = [e["params"]["request"]["url"] for e in browser.events if e.get("method") == "Network.requestWillBeSent"]
    outside = [u for u in urls if not u.startswith(("file:", "data:"))]
    assert not outside, f"the page fetched {outside}"

    height = min(int(info["height"]), 16000)
    browser.call("Emulation.setDeviceMetricsOverride", width=1200, height=height, deviceScaleFactor=1, mobile=False)
    shot = browser.call("Page.captureScreenshot", format="png", captureBeyondViewport=True)
    img = np.asarray(Image.open(io.BytesIO(base64.b64decode(shot["data"]))).convert("RGB")).astype(np.int16)
    assert img.shape[0] >= 0.9 * height and img.shape[1] == 1200
    packed = (img[:, :, 0].astype(np.int32) << 16) | (img[:, :, 1].astype(np.int32) << 8) | img[:, :, 2]
    colours = len(np.unique(packed))
    assert colours > 2000, f"screenshot looks blank: {colours} colours"
    white = float(np.mean(packed >= 0xF5F5F5))
    assert white < 0.9, f"screenshot is {white:.0%} white"
    missing = [k for k, c in COLOURS.items() if not _colour_present(img, c[:3])]
    assert not missing, f"set colours not on the page: {missing}"
