"""``report.html`` in a real browser: Debian's headless chromium opens the page offline, the
DevTools protocol reports every image decoded (``naturalWidth``) and no request leaving the
file, and a full-page screenshot shows the figures (many colours, each set's colour). The
interactive 3D view (:mod:`wrenchplan.report.viewer`): the WebGL canvas shows the polytopes
and the robot, one checkbox per layer of ``scene.glb`` hides its layer, a drag turns the view
and "reset view" brings it back, and nothing is fetched. WebGL runs on SwiftShader (software)
under ``--disable-gpu``.

The DevTools client is the standard library only: a minimal websocket over ``socket``.
Skipped, with the reason, only when no chromium is installed.
"""

from __future__ import annotations

import base64
import io
import json
import os
import re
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
         "--disable-default-apps", "--disable-extensions", "--mute-audio", "--hide-scrollbars",
         "--use-angle=swiftshader", "--enable-unsafe-swiftshader")  # WebGL in software (the 3D view)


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


# ---- the interactive 3D view -------------------------------------------------------------

BACKGROUND = (0xF4, 0xF6, 0xF9)  # the viewer's clear colour (tools/viewer/viewer.js)


def _glb_json(glb: bytes) -> dict:
    n = struct.unpack("<I", glb[12:16])[0]
    return json.loads(glb[20:20 + n])


def glb_layers(glb: bytes) -> list:
    """The layer labels the view must offer: the children of the scene's root (through a
    single empty wrapper node), named as in the file, ``name_<i>`` nodes sharing ``name_*``."""
    j = _glb_json(glb)
    nodes = j["nodes"]
    roots = j["scenes"][j.get("scene", 0)]["nodes"]
    while len(roots) == 1 and "mesh" not in nodes[roots[0]] and nodes[roots[0]].get("children"):
        roots = nodes[roots[0]]["children"]
    out = []
    for i in roots:
        name = nodes[i].get("name", "")
        label = re.sub(r"_\d+$", "_*", name)
        if label not in out:
            out.append(label)
    return out


def _polytope_layer(label: str) -> bool:
    return label == "polytopes" or label.split(" (")[0].removesuffix("_force") in COLOURS


def _robot_layer(label: str) -> bool:
    return label.startswith("robot") or label in ("link_*", "joint_*")


def _hsv(img: np.ndarray) -> tuple:
    """Hue [degrees], saturation and value [0-1] of an int ``(H, W, 3)`` image."""
    x = img.astype(float) / 255.0
    mx, mn = x.max(axis=2), x.min(axis=2)
    c = np.where(mx > mn, mx - mn, 1.0)
    r, g, b = x[..., 0], x[..., 1], x[..., 2]
    h = np.where(mx == r, (g - b) / c % 6.0, np.where(mx == g, (b - r) / c + 2.0, (r - g) / c + 4.0)) * 60.0
    return h, np.where(mx > 0, (mx - mn) / np.where(mx > 0, mx, 1.0), 0.0), mx


def _hue_pixels(img: np.ndarray, rgb) -> int:
    """Pixels of ``rgb``'s hue (within 10 degrees), saturated (>= 0.3): the set's colour
    however lit and blended with the background."""
    h, s, v = _hsv(img)
    h0 = float(_hsv(np.asarray(rgb[:3], float).reshape(1, 1, 3))[0][0, 0])
    dh = np.abs((h - h0 + 180.0) % 360.0 - 180.0)
    return int(np.sum((dh <= 10.0) & (s >= 0.3) & (v >= 0.25)))


def _grey(img: np.ndarray) -> np.ndarray:
    """Mask of the neutral grey pixels (the robot's meshes and skeleton), not the background."""
    spread = img.max(axis=2) - img.min(axis=2)
    value = img.mean(axis=2)
    off_bg = np.abs(img - np.array(BACKGROUND)).max(axis=2) > 14
    return (spread <= 6) & (value >= 40) & (value <= 240) & off_bg


def _open_view(browser, page) -> dict:
    browser.call("Network.enable")
    browser.call("Page.enable")
    browser.call("Page.navigate", url=page.as_uri())
    browser.wait_event("Page.loadEventFired")
    end = time.monotonic() + 60
    while True:
        state = json.loads(browser.call("Runtime.evaluate", returnByValue=True, expression=(
            "(() => { const v = document.querySelector('.wp-viewer'); const c = v.querySelector('.wp-canvas');"
            " const r = (c.querySelector('canvas') || c).getBoundingClientRect();"
            " return JSON.stringify({ready: v.dataset.ready || null, error: v.dataset.error || null,"
            "  layers: Array.from(v.querySelectorAll('input[type=checkbox]')).map(i => [i.dataset.layer, i.checked]),"
            "  reset: !!v.querySelector('button.wp-reset'), caption: v.querySelector('figcaption').innerText,"
            "  canvas: !!c.querySelector('canvas'),"
            "  box: [r.x + window.scrollX, r.y + window.scrollY, r.width, r.height]}); })()"))["result"]["value"])
        if state["ready"] or state["error"] or time.monotonic() > end:
            return state
        time.sleep(0.1)


def _canvas_shot(browser, box) -> np.ndarray:
    from PIL import Image

    x, y, w, h = box
    shot = browser.call("Page.captureScreenshot", format="png", captureBeyondViewport=True,
                        clip={"x": x, "y": y, "width": w, "height": h, "scale": 1})
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(shot["data"]))).convert("RGB")).astype(np.int16)


def _toggle(browser, labels) -> None:
    for label in labels:
        browser.call("Runtime.evaluate", expression=(
            f"document.querySelector('.wp-viewer input[data-layer={json.dumps(label)}]').click()"))


def _drag(browser, box, dx: float) -> None:
    x, y, w, h = box
    browser.call("Runtime.evaluate", expression=f"window.scrollTo(0, {y - 20})")
    top = browser.call("Runtime.evaluate", returnByValue=True, expression=(
        "document.querySelector('.wp-canvas canvas').getBoundingClientRect().top"))["result"]["value"]
    cx, cy = x + w / 2, top + h / 2
    browser.call("Input.dispatchMouseEvent", type="mousePressed", x=cx, y=cy, button="left", buttons=1, clickCount=1)
    for k in range(1, 11):
        browser.call("Input.dispatchMouseEvent", type="mouseMoved", x=cx + dx * k / 10, y=cy + 20 * k / 10,
                     button="left", buttons=1)
    browser.call("Input.dispatchMouseEvent", type="mouseReleased", x=cx + dx, y=cy + 20, button="left", buttons=0,
                 clickCount=1)


def test_interactive_view_renders_toggles_and_turns(browser, tmp_path_factory):
    _, out, _ = tiny_report_dir(tmp_path_factory)
    glb = (out / "scene.glb").read_bytes()
    state = _open_view(browser, (out / "report.html").resolve())
    assert state["ready"] == "1" and state["error"] is None and state["canvas"], state
    labels = [name for name, _ in state["layers"]]
    assert labels == glb_layers(glb) and all(on for _, on in state["layers"]), state["layers"]
    assert state["reset"] and "1 N = " in state["caption"], state
    assert state["box"][2:] == [900, 600]
    polytopes = [lab for lab in labels if _polytope_layer(lab)]
    robot = [lab for lab in labels if _robot_layer(lab)]
    assert polytopes and robot, labels

    full = _canvas_shot(browser, state["box"])
    assert full.shape[:2] == (600, 900)
    drawn = float(np.mean(np.abs(full - np.array(BACKGROUND)).max(axis=2) > 14))
    assert drawn > 0.03, f"the 3D view is blank ({drawn:.1%} of the canvas drawn)"
    # W_e_d's blue is also the task-frame marker's: the other sets' colours belong to the polytopes alone
    sets = [k for k in COLOURS if k != "W_e_d"]
    shown = {k: _hue_pixels(full, COLOURS[k]) for k in sets}
    assert max(shown.values()) >= 500, f"no polytope colour in the 3D view: {shown}"

    _toggle(browser, polytopes)
    bare = _canvas_shot(browser, state["box"])
    assert np.abs(bare - full).max(axis=2).astype(bool).mean() > 0.02, "unchecking the polytopes changed nothing"
    hidden = {k: _hue_pixels(bare, COLOURS[k]) for k in sets}
    assert all(n < 60 for n in hidden.values()), f"polytope colours left with the polytopes unchecked: {hidden}"
    _toggle(browser, robot)
    no_robot = _canvas_shot(browser, state["box"])
    robot_px = np.abs(bare - no_robot).max(axis=2) > 14  # what the robot layer draws (grey, tinted behind glass)
    grey = int(np.sum(robot_px & _grey(bare)))
    assert grey >= 200 and grey >= 0.3 * robot_px.sum(), \
        f"the robot is not on screen in grey: {grey} grey of {int(robot_px.sum())} pixels it draws"
    _toggle(browser, polytopes + robot)
    assert np.array_equal(_canvas_shot(browser, state["box"]), full), "re-checking the layers did not restore the view"

    _drag(browser, state["box"], 150)  # OrbitControls: a left drag turns the view
    turned = _canvas_shot(browser, state["box"])
    assert np.abs(turned - full).max(axis=2).astype(bool).mean() > 0.02, "a drag did not turn the view"
    browser.call("Runtime.evaluate", expression="document.querySelector('.wp-viewer button.wp-reset').click()")
    assert np.abs(_canvas_shot(browser, state["box"]) - full).max() <= 2, "reset view did not return to the first view"

    urls = [e["params"]["request"]["url"] for e in browser.events if e.get("method") == "Network.requestWillBeSent"]
    outside = [u for u in urls if not u.startswith(("file:", "data:"))]
    assert not outside, f"the 3D view fetched {outside}"


# ---- the view's page and files, without a browser ------------------------------------------

MOUNT = re.compile(r'WrenchplanViewer\.mount\(document\.getElementById\("viewer-[^"]+"\), "([A-Za-z0-9+/=]+)"\)')


def test_view_shows_the_bytes_of_scene_glb_and_the_bundle_once(tmp_path_factory):
    from wrenchplan.report.viewer import viewer_script

    _, out, _ = tiny_report_dir(tmp_path_factory)
    page = (out / "report.html").read_text(encoding="utf-8")
    mounts = MOUNT.findall(page)
    assert len(mounts) == 1 and base64.b64decode(mounts[0]) == (out / "scene.glb").read_bytes()
    bundle = viewer_script()
    assert page.count(bundle) == 1 and "</script" not in bundle.lower()
    view = page.index('<figure class="wp-viewer"')  # after the configuration section, before the polytopes
    assert page.index("<h2>Configuration</h2>") < view < page.index("<h2>Wrench polytopes</h2>")
    md = (out / "report.md").read_text(encoding="utf-8")
    assert "Interactive 3D view (in `report.html`; here the same scene: [scene.glb](scene.glb)" in md
    assert "1 N = " in md.split("Interactive 3D view (in")[1].split("\n")[0]


def test_viewer_assets_are_package_data_and_the_build_is_pinned():
    import fnmatch
    import tomllib
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    globs = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["wrenchplan.report"]
    assets = [p.relative_to(root / "wrenchplan" / "report").as_posix()
              for p in (root / "wrenchplan" / "report" / "assets").iterdir()]
    assert "assets/viewer.min.js" in assets and any("LICENSE" in a for a in assets)
    assert all(any(fnmatch.fnmatch(a, g) for g in globs) for a in assets), (assets, globs)
    pins = json.loads((root / "tools" / "viewer" / "package.json").read_text())["devDependencies"]
    assert set(pins) == {"three", "esbuild"} and all(re.fullmatch(r"\d+\.\d+\.\d+", v) for v in pins.values()), pins


def test_map_report_shows_the_best_kept_plan_or_says_why_not(tmp_path):
    from click.testing import CliRunner

    from wrenchplan.cli.map import map_cmd
    from wrenchplan.report.build import build_report

    from conftest import TINY_TASK

    out = tmp_path / "m"
    res = CliRunner().invoke(map_cmd, [str(TINY_TASK), "--vary", "task.position.x=0.2:0.7:0.5", "--out", str(out),
                                       "--keep-plans", "--workers", "1", "-q"])
    assert res.exit_code == 0, res.output
    build_report(out)
    page = (out / "report.html").read_text(encoding="utf-8")
    mounts = MOUNT.findall(page)
    assert len(mounts) == 1 and base64.b64decode(mounts[0]) == (out / "scene.glb").read_bytes()
    assert "the kept plan <code>plans/0/</code> (task.position.x = 0.2" in page  # the feasible point
    assert glb_layers((out / "scene.glb").read_bytes())
    shutil.rmtree(out / "plans")
    (out / "scene.glb").unlink()
    build_report(out, overwrite=True)
    page = (out / "report.html").read_text(encoding="utf-8")
    assert not MOUNT.findall(page) and "WrenchplanViewer" not in page and not (out / "scene.glb").exists()
    assert "No 3D view: this map keeps no plans" in (out / "report.md").read_text(encoding="utf-8")
