"""The page `maxpath view` writes, measured: its size against the .glb it embeds, the time it takes
to load in headless Chromium, and the time one frame's update takes.

    python benchmarks/bench_view.py [--objects 1000] [--frames 1000] [--repeat 1]

Needs the system's Chromium and tests/js's playwright-core (``npm ci --prefix tests/js``); the
page is played by tests/js/view_page.mjs, as in the browser test. *Load* is from the page's
navigation to the viewer being ready (the .glb decoded and parsed by GLTFLoader, the scene
measured, every trail read from the mixer, the first frame drawn); *one frame* is the mean over
100 frames of setting a frame as the scrubber does (the mixer, the scene's matrices, the frusta
and trails, a WebGL draw through SwiftShader, the CPU renderer headless Chromium has here).
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from common import PROJECT, arguments, environment, scene_file, wall  # noqa: E402
from scenes import scene  # noqa: E402

JS = os.path.join(PROJECT, "tests", "js")


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    raise SystemExit("bench_view needs Chromium (Debian: apt-get install chromium)")


def play(page: str, browser: str) -> dict:
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as fh:
        json.dump([{"page": page, "steps": [{"timeUpdate": 100}]}], fh)
    try:
        out = subprocess.run(["node", os.path.join(JS, "view_page.mjs"), browser, fh.name], check=True,
                             capture_output=True, text=True, cwd=JS, timeout=1800).stdout
    finally:
        os.remove(fh.name)
    (result,) = json.loads(out)
    if result["requests"] or result["console_errors"] or result["page_errors"]:
        raise SystemExit(f"the page did not play offline and cleanly: {result}")
    return result


def main(argv=None):
    args = arguments(__doc__, 1000, 1000, 1).parse_args(argv)
    browser = chromium()
    env = environment()
    exe = [sys.executable, "-m", "maxpath.cli"]
    with tempfile.TemporaryDirectory() as d:
        src = scene_file(d, "bench.json", scene("follow_bank", args.frames, args.objects))
        glb, page = os.path.join(d, "bench.glb"), os.path.join(d, "bench.html")
        bake_s = min(wall(exe + ["-q", "bake", src, "-o", glb], env) for _ in range(args.repeat))
        view_s = min(wall(exe + ["-q", "view", src, "-o", page], env) for _ in range(args.repeat))
        g, p = os.path.getsize(glb), os.path.getsize(page)
        runs = [play(page, browser) for _ in range(args.repeat)]
        load = min(r["load_ms"] for r in runs)
        update = min(r["update_ms"] for r in runs)
    print(f"{args.objects} objects x {args.frames} frames")
    print(f"  .glb (maxpath bake)          {g / 1e6:10.2f} MB   bake {bake_s:6.2f} s")
    print(f"  page (maxpath view)          {p / 1e6:10.2f} MB   view {view_s:6.2f} s")
    rest = (p - 4 * g / 3) / 1e3
    print(f"  page / .glb                  {p / g:10.3f}      (base64: 4/3; the rest: {rest:.0f} kB of "
          "three.js, the viewer and HTML)")
    print(f"  load in headless Chromium    {load / 1e3:10.2f} s")
    print(f"  one frame's update           {update:10.2f} ms")


if __name__ == "__main__":
    main()
