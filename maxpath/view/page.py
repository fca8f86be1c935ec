"""The page ``maxpath view`` writes: one HTML file with the .glb embedded (base64) and the page's
script (three.js bundled with viewer/src/view.js at build time) inline; no other file, no network.

- :func:`scene_page`: a scene baked in memory (the bytes ``maxpath bake -o x.glb`` writes), or
  onto the user's model (the bytes ``bake --onto`` writes);
- :func:`file_page`: a .glb as it is, or a .gltf made into one .glb (its buffers and images);
- :func:`diff_page`: two motions in one view, with the comparison's plots and verdict.
"""
from __future__ import annotations

import base64
import html
import json
import os
import tempfile
from typing import List, Optional, Sequence, Tuple

from .. import __version__
from ..errors import MaxpathError
from . import bundle

UNIT_NAMES = {1.0: "m", 0.01: "cm", 0.001: "mm", 0.0254: "in", 0.3048: "ft", 1000.0: "km", 0.9144: "yd"}


def unit_name(meters_per_unit: float) -> str:
    for mpu, name in UNIT_NAMES.items():
        if abs(meters_per_unit - mpu) <= 1e-9 * mpu:
            return name
    return f"units of {meters_per_unit:g} m"


def _assets() -> Tuple[str, str]:
    """(the page's script, the licences of what it bundles), as the build made them."""
    try:
        with open(os.path.join(bundle.ASSETS, bundle.SCRIPT), encoding="utf-8") as fh:
            script = fh.read()
        with open(os.path.join(bundle.ASSETS, bundle.LICENSES), encoding="utf-8") as fh:
            licences = fh.read()
    except OSError:
        raise MaxpathError("maxpath view: the page's script (three.js and the viewer, bundled when "
                           "maxpath is built) is not installed: reinstall maxpath with `pip install .` "
                           "on a machine with node and npm") from None
    return script, licences


def _json_for_script(value) -> str:
    """JSON safe inside <script>: no "</" can close the element, no U+2028/9 surprises."""
    text = json.dumps(value, ensure_ascii=False, separators=(",", ":"))
    return text.replace("</", "<\\/").replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")


STYLE = """
:root { color-scheme: dark; font: 13px/1.35 system-ui, sans-serif; }
html, body { margin: 0; height: 100%; background: #1e2126; color: #dde; overflow: hidden; }
#maxpath-app { display: grid; grid-template-columns: 250px 1fr; grid-template-rows: auto 1fr auto;
  height: 100%; }
header { grid-column: 1 / 3; display: flex; gap: 10px; align-items: center; padding: 5px 10px;
  background: #15171b; border-bottom: 1px solid #333; flex-wrap: wrap; }
header h1 { font-size: 14px; margin: 0 8px 0 0; font-weight: 600; }
aside { overflow: auto; padding: 6px 10px; background: #191b20; border-right: 1px solid #333; }
aside h2 { font-size: 12px; text-transform: uppercase; letter-spacing: .05em; color: #99a;
  margin: 10px 0 4px; }
#maxpath-objects { list-style: none; margin: 0; padding: 0; }
#maxpath-objects li { display: flex; gap: 6px; align-items: center; padding: 1px 2px; }
#maxpath-objects li.selected { background: #3b3a22; }
#maxpath-objects .name { cursor: pointer; flex: 1; overflow: hidden; text-overflow: ellipsis;
  white-space: nowrap; }
#maxpath-warnings { margin: 0; padding-left: 16px; color: #fc6; }
#maxpath-canvas { position: relative; overflow: hidden; min-height: 200px; }
#maxpath-canvas canvas { display: block; position: absolute; left: 0; top: 0; }
.labels { position: absolute; inset: 0; pointer-events: none; }
.label { font: 11px system-ui, sans-serif; color: #eee; background: rgba(0,0,0,.45);
  padding: 0 3px; border-radius: 2px; transform: translate(8px, -8px); }
.label.selected { color: #ffeb3b; outline: 1px solid #ffeb3b; }
footer { grid-column: 1 / 3; display: flex; gap: 8px; align-items: center; padding: 5px 10px;
  background: #15171b; border-top: 1px solid #333; }
footer input[type=range] { flex: 1; }
button, select { background: #2a2e35; color: #dde; border: 1px solid #444; border-radius: 3px;
  padding: 2px 7px; font: inherit; }
button:hover { background: #353a43; }
#maxpath-frame { min-width: 88px; font-variant-numeric: tabular-nums; }
#maxpath-time { min-width: 70px; font-variant-numeric: tabular-nums; color: #99a; }
#maxpath-grid { color: #99a; }
#maxpath-error, #maxpath-nogl { position: absolute; top: 40%; left: 10%; right: 10%;
  padding: 12px; background: #422; color: #fcc; border: 1px solid #844; z-index: 3; }
#maxpath-diff { margin-top: 8px; }
#maxpath-diff .ok { color: #8e8; } #maxpath-diff .bad { color: #f77; }
#maxpath-diff figure { margin: 6px 0; } #maxpath-diff figcaption { font-size: 11px; color: #aab; }
#maxpath-diff canvas { width: 100%; cursor: pointer; border: 1px solid #333; }
#maxpath-worst { margin: 4px 0; }
#maxpath-table { font-size: 10px; overflow: auto; background: #15171b; padding: 4px; }
#maxpath-app.diff { grid-template-columns: 440px 1fr; }
.keys { color: #889; font-size: 11px; }
label { white-space: nowrap; }
"""

BODY = """<div id="maxpath-app">
<header>
  <h1 id="maxpath-title"></h1>
  <span>view:</span>
  <button id="maxpath-view-perspective" title="perspective (P)">persp</button>
  <button id="maxpath-view-top" title="3ds Max's top view (T)">top</button>
  <button id="maxpath-view-front" title="3ds Max's front view (R)">front</button>
  <button id="maxpath-view-side" title="3ds Max's right view (S)">side</button>
  <button id="maxpath-frame-sel" title="frame the selection, or everything (F)">frame</button>
  <label>look through <select id="maxpath-through"><option value="">(orbit)</option></select></label>
  <label><input type="checkbox" id="maxpath-show-axes" checked> axes</label>
  <label><input type="checkbox" id="maxpath-show-names" checked> names</label>
  <label><input type="checkbox" id="maxpath-show-paths" checked> paths</label>
  <label><input type="checkbox" id="maxpath-show-trails" checked> trails</label>
  <label><input type="checkbox" id="maxpath-show-grid" checked> grid</label>
  <span id="maxpath-grid"></span>
</header>
<aside>
  <div id="maxpath-diff" hidden>
    <h2>Difference</h2>
    <div id="maxpath-verdict"></div>
    <div id="maxpath-tolerances"></div>
    <button id="maxpath-worst"></button>
    <div id="maxpath-plots"></div>
    <pre id="maxpath-table"></pre>
  </div>
  <h2>Objects</h2>
  <ul id="maxpath-objects"></ul>
  <h2 id="maxpath-warnings-title"></h2>
  <ul id="maxpath-warnings"></ul>
  <h2>About</h2>
  <div id="maxpath-about"></div>
  <p class="keys">Space play/pause, &larr; &rarr; step a frame, Home/End, L loop, F frame,
  T/R/S/P views; drag to orbit, right-drag to pan, wheel to zoom; click a name to select
  (shift: add).</p>
</aside>
<main id="maxpath-canvas">
  <div id="maxpath-error" hidden></div>
  <div id="maxpath-nogl" hidden>This browser gives the page no WebGL: the motion cannot be drawn
  (the #check output still works).</div>
</main>
<footer>
  <button id="maxpath-first" title="first frame (Home)">|&lt;</button>
  <button id="maxpath-prev" title="previous frame (&larr;)">&lt;</button>
  <button id="maxpath-play" title="play/pause (Space)">&#9654;</button>
  <button id="maxpath-next" title="next frame (&rarr;)">&gt;</button>
  <button id="maxpath-last" title="last frame (End)">&gt;|</button>
  <input type="range" id="maxpath-scrub" min="0" max="0" step="1" value="0">
  <span id="maxpath-frame"></span><span id="maxpath-time"></span>
  <label><input type="checkbox" id="maxpath-loop"> loop</label>
  <select id="maxpath-rate" title="playback"><option value="every">every frame</option>
    <option value="real">real time</option></select>
</footer>
</div>
"""


def render_page(glbs: Sequence[Tuple[str, bytes]], meta: dict) -> bytes:
    """The HTML page: ``glbs`` (label, .glb bytes) embedded, the first the main motion; ``meta``
    (title, units, up_axis_text, warnings, about, diff) for the panel."""
    script, licences = _assets()
    title = html.escape(meta.get("title") or "motion")
    # a strict policy: the page can load nothing (no connection, no other script, no frame); the
    # glTF's own images decode from blob: URLs the loader makes
    csp = ("default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
           "img-src data: blob:; connect-src data: blob:; worker-src blob:; base-uri 'none'; "
           "form-action 'none'")
    parts = [
        "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n",
        f'<meta http-equiv="Content-Security-Policy" content="{csp}">\n',
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n',
        f'<meta name="generator" content="maxpath {html.escape(__version__)}">\n',
        f"<title>maxpath view: {title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n",
        BODY,
        '<script type="application/json" id="maxpath-meta">', _json_for_script(meta), "</script>\n",
    ]
    for label, data in glbs:
        parts += [f'<script type="application/gltf-binary+base64" data-label="{html.escape(label)}">',
                  base64.b64encode(data).decode("ascii"), "</script>\n"]
    parts += [f"<!--\n{licences.replace('--', '- -')}\n-->\n",
              "<script>", script, "</script>\n</body>\n</html>\n"]
    return "".join(parts).encode("utf-8")


def _meta(title: str, warnings: Sequence[str], mpu: float, about: List[str]) -> dict:
    return {"title": title, "warnings": list(warnings), "about": about,
            "units": {"meters_per_unit": 1.0, "name": "m", "scene_meters_per_unit": mpu,
                      "scene_name": unit_name(mpu)},
            "up_axis_text": "Y (glTF; 3ds Max's Z)"}


def glb_bytes(scene, options, check=None, given: Optional[Sequence[str]] = None):
    """(the .glb ``bake -o x.glb`` writes, its report), built in memory: the pipeline's steps
    for the glb format (its options contract, ``check`` on the warnings), then the glTF
    writer's document as GLB bytes."""
    from ..formats import FORMATS, check_options
    from ..formats.gltf.write import to_bytes
    from ..pipeline import BakeReport, prepare
    fmt = FORMATS["glb"]
    check_options(fmt, options, None, given)
    data = prepare(scene, options, fmt)
    if check:
        check(data.warnings)
    out = to_bytes(data, "glb", options)
    return out, BakeReport("", "glb", len(data.objects), len(data.frames), data.warnings,
                           sum(n.kind == "computed" for n in data.nodes))


def scene_glb(scene, options, onto: Optional[str] = None, mapping=(), check=None,
              given: Optional[Sequence[str]] = None):
    """(the .glb bytes ``bake`` writes for ``scene``, its report): built in memory; onto the
    user's model (``onto``) through the onto mode, in a private temporary folder."""
    if onto is None:
        return glb_bytes(scene, options, check, given)
    from ..assets import AssetTarget, bake_onto_asset
    with tempfile.TemporaryDirectory(prefix="maxpath-view-") as tmp:
        out = os.path.join(tmp, "onto.glb")
        report = bake_onto_asset(scene, out, AssetTarget("onto", onto, tuple(mapping)), options, "glb",
                                 check=check, given=given)
        with open(out, "rb") as fh:
            return fh.read(), report


def scene_page(scene, options, onto: Optional[str] = None, mapping=(), check=None,
               given: Optional[Sequence[str]] = None, reader_warnings: Sequence[str] = ()):
    """(the page's bytes, the bake's report) for ``scene``."""
    data, report = scene_glb(scene, options, onto, mapping, check, given)
    src = os.path.basename(scene.file) if scene.file else "scene"
    mpu = scene.units.meters_per_unit
    about = [f"{src}: {len(scene.objects)} object(s), {scene.time.fps:g} fps, frames "
             f"{scene.time.start:g} to {scene.time.end:g}, 1 unit = {mpu:g} m ({unit_name(mpu)})"]
    if onto:
        about.append(f"onto the model {os.path.basename(onto)}")
    about.append(f"baked by maxpath {__version__} into a {len(data):,}-byte .glb (embedded)")
    warnings = list(reader_warnings) + [w.text() for w in report.warnings]
    meta = _meta(src + (f" onto {os.path.basename(onto)}" if onto else ""), warnings, mpu, about)
    meta["units"].update({"meters_per_unit": mpu, "name": unit_name(mpu)})
    return render_page([("", data)], meta), report


def file_glb(path: str) -> bytes:
    """A glTF file as one .glb: a .glb as it is; a .gltf with its buffers and images (data URIs
    or files beside it, read as onto mode reads models) merged into the BIN chunk."""
    from ..formats.gltf.container import glb_parts, load, read_regular
    from ..formats.gltf.onto import _merge_into_bin
    f = load(path)
    if f.glb:
        return read_regular(path, path)

    class _Model:  # what _merge_into_bin reads: the file
        file = f
    doc = json.loads(json.dumps(f.doc))
    blob = _merge_into_bin(_Model(), doc)  # type: ignore[arg-type]
    return b"".join(glb_parts(doc, blob))


def file_page(path: str) -> bytes:
    data = file_glb(path)
    name = os.path.basename(path)
    about = [f"{name}: {len(data):,} bytes of glTF (embedded" + (")" if path.lower().endswith(".glb")
                                                               else ", its buffers merged into one .glb)")]
    meta = _meta(name, [], 1.0, about)
    return render_page([("", data)], meta)


def diff_page(sides: Sequence[Tuple[str, bytes]], result) -> bytes:
    """The diff report: both motions (``sides``: label, .glb) in one view, a plot per object of
    the position and rotation difference over the frames, the worst frame, the tolerances and
    the verdict as ``diff`` prints them."""
    objects = [{"name": o.name, "frames": [float(f) for f in o.frames],
                "position": [float(v) for v in o.position_errors],
                "rotation": [float(v) for v in o.rotation_errors_deg]}
               for o in result.objects if o.frames is not None]
    worst = result.worst()
    table = result.table()
    diff = {"ok": result.ok, "verdict": table.rstrip().splitlines()[-1], "table": table,
            "pos_tol": result.pos_tol, "rot_tol_deg": result.rot_tol_deg, "units": unit_name(result.units),
            "tolerances": f"tolerances: position {result.pos_tol:g} units ({result.units:g} m per unit), "
                          f"rotation {result.rot_tol_deg:g} deg",
            "worst": None if worst is None else {"object": worst[0], "frame": worst[1], "what": worst[2]},
            "objects": objects, "a": result.a, "b": result.b}
    about = [f"A: {result.a} (blue)", f"B: {result.b} (orange)"]
    shown = [label for label, _ in sides]
    if len(shown) < 2:
        about.append("drawn: " + (", ".join(shown) or "neither side") + " (a USD side is compared, "
                     "not drawn)")
    meta = _meta(f"diff: {os.path.basename(result.a)} and {os.path.basename(result.b)}", [], result.units,
                 about)
    meta["units"].update({"meters_per_unit": result.units, "name": unit_name(result.units)})
    meta["diff"] = diff
    return render_page(list(sides), meta)


def diff_report(a: str, b: str, result, frames, strict: bool, limits) -> bytes:
    """``maxpath diff A B --html``: each side that is a scene baked to a .glb in memory (at the
    compared frames), a glTF file as one .glb; a USD side is compared, not drawn."""
    from ..options import BakeOptions, FrameOptions
    from ..readers import load_scene
    sides = []
    for label, path in (("A", a), ("B", b)):
        if is_gltf(path):
            sides.append((label, file_glb(path)))
        elif path.lower().endswith((".json", ".xml")):
            scene = load_scene(path, strict=strict, limits=limits)
            sides.append((label, glb_bytes(scene, BakeOptions(frames=FrameOptions(range=frames)))[0]))
    return diff_page(sides, result)


PAGE_EXTENSIONS = (".html", ".htm")


def is_gltf(path: str) -> bool:
    return path.lower().endswith((".glb", ".gltf"))


def check_page_target(output: str, inputs: Sequence[str]) -> None:
    """The page's path: an .html file that replaces none of the inputs, in a writable folder."""
    from ..atomic import check_target
    from ..errors import UsageError
    if not output.lower().endswith(PAGE_EXTENSIONS):
        raise UsageError(f"{output}: the page is an HTML file: name it .html")
    check_target(output, inputs, "an input")


def source_page(source: str, options, onto: Optional[str], map_file: Optional[str], strict: bool, limits):
    """(page, bake report or None, the reader's warnings) for ``maxpath view SOURCE``: a scene
    baked (onto ``onto`` with ``map_file``'s mapping), or a glTF file as it is."""
    from ..errors import UsageError
    if source.lower().endswith((".usd", ".usda", ".usdc", ".usdz")):
        raise UsageError(f"{source}: maxpath view plays scenes and glTF files, not USD: view the "
                         "scene it was baked from, or a .glb bake of it")
    if map_file and not onto:
        raise UsageError("--map goes with --onto")
    if is_gltf(source):
        fr = options.frames
        if onto or fr.range is not None or fr.substeps != 1 or options.objects:
            raise UsageError(f"{source}: a glTF file is shown as it is: --onto, --frames, --substeps "
                             "and --object apply to scenes")
        return file_page(source), None, []
    from ..readers import load_scene
    found: list = []
    scene = load_scene(source, strict=strict, limits=limits, warnings=found)
    known = [o.name for o in scene.objects] + [n.name for n in scene.nodes if n.computed]
    for name in options.objects or ():
        if name not in known:
            raise UsageError(f"{scene.file}: --object: no object named {name!r} (objects: "
                             f"{', '.join(known[:20])}{', ...' if len(known) > 20 else ''})")
    mapping: tuple = ()
    if map_file:
        from ..matching import read_map
        names = [o.name for o in scene.objects] + [n.name for n in scene.nodes]
        mapping = tuple(read_map(map_file, names).items())
    html, report = scene_page(scene, options, onto, mapping, reader_warnings=[w.text() for w in found])
    return html, report, found
