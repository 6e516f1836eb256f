#!/usr/bin/env python3
"""Opens a page in headless Chromium and screenshots it every few seconds, as an operator's
screen would show it: a browser test's eyes (stdlib only; Chromium over --remote-debugging-pipe).

usage: watch.py URL OUT_DIR SECONDS [WIDTH HEIGHT]

Writes OUT_DIR/shot-NN.png (NN from 00) every INTERVAL_S (env, default 3) seconds until SECONDS
have passed or OUT_DIR/stop exists, and the page's console errors to stderr. Chromium is
$CHROMIUM or /usr/lib/chromium/chromium (Debian's `chromium` package). It renders WebGL with
SwiftShader (no GPU here) and never reaches beyond loopback: background networking, component
updates and sync are off.

Adapted from the workplace's cdp_shot.py (../shared/tools), which the project must not use at
run time.
"""
import base64
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time

url, out_dir, seconds = sys.argv[1], sys.argv[2], float(sys.argv[3])
w = int(sys.argv[4]) if len(sys.argv) > 4 else 1600
h = int(sys.argv[5]) if len(sys.argv) > 5 else 1000
interval = float(os.environ.get("INTERVAL_S", "3"))
chromium = os.environ.get("CHROMIUM") or next(
    (p for p in ("/usr/lib/chromium/chromium", shutil.which("chromium") or "") if p and os.path.exists(p)), None
)
if not chromium:
    sys.exit("no chromium: install Debian's `chromium` package (scripts/test.sh does) or set CHROMIUM")
profile = tempfile.mkdtemp(prefix="huddle-chromium-")

cmd_r, cmd_w = os.pipe()  # Chromium reads commands on fd 3
res_r, res_w = os.pipe()  # and writes replies on fd 4
args = [
    chromium, "--headless", "--no-sandbox", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-dev-shm-usage", f"--user-data-dir={profile}",
    "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-features=Vulkan",
    f"--window-size={w},{h}", "--hide-scrollbars", "--mute-audio",
    "--remote-debugging-pipe", "about:blank",
]


def pipes():
    os.dup2(cmd_r, 3)
    os.dup2(res_w, 4)


proc = subprocess.Popen(args, pass_fds=(3, 4), preexec_fn=pipes, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
os.close(cmd_r)
os.close(res_w)
buf = b""
next_id = 0


def send(method, params=None, session=None):
    global next_id
    next_id += 1
    msg = {"id": next_id, "method": method, "params": params or {}}
    if session:
        msg["sessionId"] = session
    os.write(cmd_w, json.dumps(msg).encode() + b"\0")
    return next_id


def read(timeout):
    global buf
    ready, _, _ = select.select([res_r], [], [], timeout)
    if not ready:
        return []
    chunk = os.read(res_r, 1 << 20)
    if not chunk:
        raise RuntimeError("chromium closed its pipe")
    buf += chunk
    parts = buf.split(b"\0")
    buf = parts.pop()
    return [json.loads(p) for p in parts if p]


def note(m):
    if m.get("method") == "Runtime.exceptionThrown":
        print("page exception:", json.dumps(m["params"]["exceptionDetails"])[:300], file=sys.stderr)
    elif m.get("method") == "Runtime.consoleAPICalled" and m["params"]["type"] in ("error", "assert"):
        text = " ".join(str(a.get("value", a.get("description", ""))) for a in m["params"]["args"])
        print("console error:", text[:300], file=sys.stderr)


def call(method, params=None, session=None, timeout=60):
    i = send(method, params, session)
    end = time.time() + timeout
    while time.time() < end:
        for m in read(0.5):
            if m.get("id") == i:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            note(m)
    raise TimeoutError(method)


try:
    target = call("Target.createTarget", {"url": "about:blank"})["targetId"]
    sid = call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
    call("Page.enable", session=sid)
    call("Runtime.enable", session=sid)
    call("Emulation.setDeviceMetricsOverride", {"width": w, "height": h, "deviceScaleFactor": 1, "mobile": False}, session=sid)
    call("Emulation.setEmulatedMedia", {"features": [{"name": "prefers-color-scheme", "value": "dark"}]}, session=sid)
    call("Page.navigate", {"url": url}, session=sid)
    start = time.time()
    n = 0
    while time.time() - start < seconds and not os.path.exists(os.path.join(out_dir, "stop")):
        until = time.time() + interval
        while time.time() < until:
            for m in read(0.25):
                note(m)
        shot = call("Page.captureScreenshot", {"format": "png"}, session=sid, timeout=120)
        path = os.path.join(out_dir, f"shot-{n:02}.png")
        with open(path + ".part", "wb") as f:
            f.write(base64.b64decode(shot["data"]))
        os.replace(path + ".part", path)  # whole files only, for the test that reads them
        print(f"{path} at {time.time() - start:.1f} s", file=sys.stderr)
        n += 1
    try:
        call("Browser.close", timeout=10)
    except Exception:
        pass
finally:
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
    shutil.rmtree(profile, ignore_errors=True)
