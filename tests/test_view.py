"""maxpath view: one self-contained page holding the very bytes `bake` writes (this file: the
page as a file; tests/test_view_browser.py plays it in headless Chromium)."""
from __future__ import annotations

import base64
import json
import os
import re
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from asset_builders import gltf_model
from maxpath.cli import main
from maxpath.view import bundle

ROOT = os.path.dirname(os.path.dirname(__file__))
SAMPLES = os.path.join(ROOT, "samples")
WALK = os.path.join(SAMPLES, "walkthrough_camera.json")
QUICK = os.path.join(SAMPLES, "quickstart.json")


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def embedded_glbs(page: bytes):
    text = page.decode("utf-8")
    return [base64.b64decode(m) for m in
            re.findall(r'<script type="application/gltf-binary\+base64"[^>]*>([^<]*)</script>', text)]


def one_line_error(r, *fragments):
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("maxpath: error: "), r.output
    assert "Traceback" not in r.output
    for f in fragments:
        assert f in lines[0], lines[0]


@pytest.mark.parametrize("sample", ["walkthrough_camera.json", "car_with_wheels.json", "vehicle_on_rig.xml"])
def test_the_page_embeds_the_bytes_bake_writes(tmp_path, sample):
    src = os.path.join(SAMPLES, sample)
    page, glb = tmp_path / "p.html", tmp_path / "b.glb"
    r = run("view", src, "-o", page)
    assert r.exit_code == 0, r.output
    assert run("bake", src, "-o", glb).exit_code == 0
    assert embedded_glbs(page.read_bytes()) == [glb.read_bytes()]
    text = page.read_text("utf-8")
    assert text.startswith("<!doctype html>") and "Content-Security-Policy" in text
    assert "default-src 'none'" in text
    # three.js and its licence come with the page: no other file is needed
    assert "Copyright 2010-2026 Three.js Authors" in text and "== three.js 0.187.0" in text
    assert not re.search(r'<script[^>]+src=|<link[^>]+href=', text)


def test_default_output_is_beside_the_scene(tmp_path):
    scene = tmp_path / "shot.json"
    scene.write_bytes(Path(QUICK).read_bytes())
    r = run("view", scene)
    assert r.exit_code == 0, r.output
    assert (tmp_path / "shot.html").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["shot.html", "shot.json"]


def test_onto_embeds_the_bytes_bake_onto_writes(tmp_path):
    model = gltf_model(tmp_path / "model.glb")
    page, glb = tmp_path / "p.html", tmp_path / "out.glb"
    assert run("view", QUICK, "--onto", model, "-o", page).exit_code == 0
    assert run("bake", QUICK, "--onto", model, "-o", glb).exit_code == 0
    assert embedded_glbs(page.read_bytes()) == [glb.read_bytes()]


def test_a_glb_is_embedded_as_it_is_and_a_gltf_as_one_glb(tmp_path):
    glb = tmp_path / "w.glb"
    assert run("bake", WALK, "-o", glb).exit_code == 0
    assert run("view", glb, "-o", tmp_path / "g.html").exit_code == 0
    assert embedded_glbs((tmp_path / "g.html").read_bytes()) == [glb.read_bytes()]
    gltf = tmp_path / "side" / "w.gltf"
    gltf.parent.mkdir()
    assert run("bake", WALK, "-o", gltf, "--no-embed").exit_code == 0  # a side .bin
    assert run("view", gltf, "-o", tmp_path / "t.html").exit_code == 0
    (merged,) = embedded_glbs((tmp_path / "t.html").read_bytes())
    (tmp_path / "merged.glb").write_bytes(merged)  # the suite's validator checks it
    from maxpath.formats.gltf.container import load
    doc = load(str(tmp_path / "merged.glb")).doc
    assert len(doc["buffers"]) == 1 and "uri" not in doc["buffers"][0]
    assert doc["animations"][0]["name"] == "maxpath"


def test_help_says_what_the_page_needs(tmp_path):
    r = run("view", "--help")
    assert r.exit_code == 0
    text = " ".join(r.output.split())
    assert "browser" in text and "network" in text and "#check" in text


@pytest.mark.broken_gltf
def test_bad_input_is_one_line_and_no_page(tmp_path):
    bad = os.path.join(ROOT, "tests", "bad_inputs", "nan.json")
    out = tmp_path / "p.html"
    one_line_error(run("view", bad, "-o", out), "nan.json")
    assert not out.exists()
    # an existing page is left as it was
    out.write_text("before")
    one_line_error(run("view", bad, "-o", out))
    assert out.read_text() == "before" and sorted(p.name for p in tmp_path.iterdir()) == ["p.html"]
    one_line_error(run("view", QUICK, "-o", tmp_path / "p.glb"), "HTML")
    one_line_error(run("view", tmp_path / "missing.json", "-o", out), "no such file")
    one_line_error(run("view", QUICK, "--object", "Nobody", "-o", out), "Nobody")
    one_line_error(run("view", QUICK, "--map", QUICK, "-o", out), "--map goes with --onto")
    one_line_error(run("view", QUICK, "-o", QUICK.replace(".json", ".html"), "--frames", "9:1"), "--frames")
    broken = tmp_path / "broken.glb"
    broken.write_bytes(b"glTF\x02\x00\x00\x00\xff\x00\x00\x00")
    one_line_error(run("view", broken, "-o", out), "broken.glb")
    assert out.read_text() == "before"


def test_an_existing_page_is_replaced_whole(tmp_path):
    out = tmp_path / "p.html"
    out.write_text("old")
    assert run("view", QUICK, "-o", out).exit_code == 0
    assert out.read_bytes().startswith(b"<!doctype html>")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.html"]  # no temporary left


def test_the_installed_bundle_is_built_from_these_sources():
    """The page's script is built from viewer/ at install time (setup.py): a stale one means the
    sources changed since (pip install -e . rebuilds it)."""
    assert bundle.built_digest(), "the page's script is not built: pip install -e . (needs node and npm)"
    assert bundle.built_digest() == bundle.inputs_digest(os.path.join(ROOT, "viewer")), \
        "the page's script is older than viewer/: run pip install -e . again"
    lic = Path(os.path.join(bundle.ASSETS, bundle.LICENSES)).read_text(encoding="utf-8")
    pins = json.loads(Path(os.path.join(ROOT, "viewer", "package.json")).read_text())["dependencies"]
    assert f"three.js {pins['three']}" in lic and "MIT License" in lic


def test_diff_html_writes_a_report_beside_the_verdict(tmp_path):
    glb, usd = tmp_path / "q.glb", tmp_path / "q.usda"
    assert run("bake", QUICK, "-o", glb).exit_code == 0
    assert run("bake", QUICK, "-o", usd).exit_code == 0
    report = tmp_path / "same.html"
    r = run("diff", QUICK, glb, "--html", report)
    assert r.exit_code == 0, r.output
    text = report.read_text("utf-8")
    assert "same within tolerance" in text and '"ok":true' in text
    # the scene is baked as bake would: the page holds the same .glb twice (A, B)
    assert embedded_glbs(report.read_bytes()) == [glb.read_bytes(), glb.read_bytes()]
    # a USD side is compared, not drawn
    r = run("diff", usd, glb, "--html", tmp_path / "usd.html")
    assert r.exit_code == 0, r.output
    assert embedded_glbs((tmp_path / "usd.html").read_bytes()) == [glb.read_bytes()]
    assert "a USD side is compared" in (tmp_path / "usd.html").read_text("utf-8")
    # refused before any work: not an .html, or an input
    one_line_error(run("diff", QUICK, glb, "--html", tmp_path / "r.txt"), "HTML")
    one_line_error(run("diff", QUICK, glb, "--html", glb), "name it .html")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["q.glb", "q.usda", "same.html", "usd.html"]


def test_bake_and_batch_write_the_page_too(tmp_path):
    """The page is a write-only format family (maxpath.formats.html): `bake -o shot.html` writes
    the very page `maxpath view` writes, and batch --format html one per scene."""
    src = os.path.join(SAMPLES, "car_with_wheels.json")
    assert run("bake", src, "-o", tmp_path / "b.html").exit_code == 0
    assert run("view", src, "-o", tmp_path / "v.html").exit_code == 0
    assert (tmp_path / "b.html").read_bytes() == (tmp_path / "v.html").read_bytes()
    one_line_error(run("bake", src, "-o", tmp_path / "m.html", "--markers"), "--markers", ".html")
    folder = tmp_path / "scenes"
    folder.mkdir()
    for name in ("quickstart.json", "walkthrough_camera.json"):
        shutil.copyfile(os.path.join(SAMPLES, name), folder / name)
    r = run("batch", folder, "-o", tmp_path / "pages", "--format", "html")
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in (tmp_path / "pages").iterdir() if not p.name.startswith(".")) == \
        ["quickstart.html", "walkthrough_camera.html"]
    page = (tmp_path / "pages" / "walkthrough_camera.html").read_bytes()
    glb = tmp_path / "w.glb"
    assert run("bake", folder / "walkthrough_camera.json", "-o", glb).exit_code == 0
    assert embedded_glbs(page) == [glb.read_bytes()]


def test_the_bake_warnings_are_on_the_page(tmp_path):
    out = tmp_path / "p.html"
    r = run("view", QUICK, "--frames", "0:48:1.25", "-o", out)
    assert r.exit_code == 0 and "warning" in r.output, r.output
    meta = json.loads(re.search(r'<script type="application/json" id="maxpath-meta">(.*?)</script>',
                                out.read_text("utf-8"), re.S).group(1))
    assert meta["warnings"] and any("47.5" in w for w in meta["warnings"]), meta["warnings"]
