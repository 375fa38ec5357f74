#!/usr/bin/python3
"""ParaView (pvbatch) opens a lattice run's fields: runs paraview_slice.py under pvbatch, with a
virtual display (Xvfb) when there is none, and checks the picture it renders.

    tests/outputs/paraview_fields.py RUN_DIR OUT.png

Exits 77 (ctest: skipped) with the reason when pvbatch or, without a display, Xvfb is missing:
ParaView is an optional test dependency (tools/install-deps.sh --optional installs it).
"""
import json
import os
import shutil
import socket
import subprocess
import sys
import time

SKIP = 77


def start_xvfb():
    """A private virtual display: the first free display number from one derived from the pid (a
    fixed one would collide with other checkouts' tests), ready once its socket accepts."""
    xvfb = shutil.which("Xvfb")
    if not xvfb:
        print("SKIPPED: no display and no Xvfb (Debian package xvfb) for pvbatch to render into")
        sys.exit(SKIP)
    for k in range(50):
        num = 100 + (os.getpid() + k) % 800
        sock = f"/tmp/.X11-unix/X{num}"
        if os.path.exists(sock) or os.path.exists(f"/tmp/.X{num}-lock"):
            continue
        p = subprocess.Popen([xvfb, f":{num}", "-screen", "0", "800x600x24", "-nolisten", "tcp"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(100):
            if p.poll() is not None:
                break
            if os.path.exists(sock):
                s = socket.socket(socket.AF_UNIX)
                try:
                    s.connect(sock)
                    return p, f":{num}"
                except OSError:
                    pass
                finally:
                    s.close()
            time.sleep(0.1)
        p.kill()
        p.wait()
    sys.exit("could not start Xvfb on any display")


def main():
    run, png = sys.argv[1], sys.argv[2]
    pvbatch = shutil.which("pvbatch")
    if not pvbatch:
        print("SKIPPED: pvbatch not found (Debian package paraview, an optional test dependency: "
              "tools/install-deps.sh --optional)")
        return SKIP
    env = dict(os.environ)
    xvfb = None
    if not env.get("DISPLAY"):
        xvfb, env["DISPLAY"] = start_xvfb()
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "paraview_slice.py")
    verdict = os.path.splitext(png)[0] + ".json"
    try:
        # A loaded machine's virtual display now and then refuses VTK's connection ("bad X server
        # connection"): such a start is tried again, anything else is a result.
        for attempt in range(3):
            for f in (png, verdict):
                if os.path.exists(f):
                    os.remove(f)
            r = subprocess.run([pvbatch, script, run, png], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True, timeout=600)
            if os.path.exists(verdict) or "bad X server connection" not in r.stdout:
                break
            print(f"pvbatch could not open the display {env['DISPLAY']} (try {attempt + 1} of 3)")
    finally:
        if xvfb:
            xvfb.terminate()
            xvfb.wait()
    if not os.path.exists(verdict):
        print(r.stdout[-4000:])
        print(f"pvbatch wrote no verdict (exit {r.returncode})")
        return 1
    with open(verdict) as f:
        v = json.load(f)
    print(v["summary"])
    for p in v["problems"]:
        print("PROBLEM:", p)
    if v["problems"]:
        return 1
    # The picture: a PNG of the requested size that is not one flat colour.
    import matplotlib.image as mpimg
    import numpy as np

    img = mpimg.imread(png)
    if img.shape[:2] != (480, 480) or float(np.ptp(img[..., :3])) < 0.1:
        print(f"{png}: {img.shape}, colour range {float(np.ptp(img[..., :3])):.3g}: not a rendered slice")
        return 1
    print(f"{png}: {img.shape[1]}x{img.shape[0]}, {len(np.unique(img.reshape(-1, img.shape[-1]), axis=0))} colours")
    return 0


if __name__ == "__main__":
    sys.exit(main())
