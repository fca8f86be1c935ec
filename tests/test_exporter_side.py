"""The maxpath side of the 3ds Max exporter: what real exports contain is read, the shipped
sample is what the script writes, and ``maxpath verify FOLDER`` turns a self-test folder into a
summary, a report to send back, and the assumption a failure points to."""
from __future__ import annotations

import json
import os
import re

from click.testing import CliRunner

import selftest_folder
from maxpath.cli import main
from maxpath.readers import loads_scene
from maxpath.verification import PROBES, verify_paths

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXPORTER = os.path.join(ROOT, "exporters", "3dsmax", "maxpath_export.ms")
SELFTEST = os.path.join(ROOT, "exporters", "3dsmax", "tests", "maxpath_selftest.ms")
SAMPLE = os.path.join(ROOT, "samples", "exporter_output.json")
RIG_SAMPLE = os.path.join(ROOT, "samples", "exporter_output_rig.json")
V4_SAMPLE = os.path.join(ROOT, "samples", "exporter_output_v4.json")


def run(*args):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


# --- what the script writes -------------------------------------------------------------------

def _keys(tree, out=None):
    out = set() if out is None else out
    if isinstance(tree, dict):
        for k, v in tree.items():
            out.add(k)
            _keys(v, out)
    elif isinstance(tree, list):
        for v in tree:
            _keys(v, out)
    return out


def _script_fields(path):
    """Every JSON member name the MAXScript writes: its format strings spell \\"name\\": , and
    names chosen at run time are the heads of #("name", text) results, the members of
    sampledBlock "name" and the two names of (if ... then "a" else "b") in a member's place."""
    with open(path, encoding="utf-8") as fh:
        text = fh.read()
    names = set(re.findall(r'\\"([a-z_0-9]+)\\": ', text))
    names |= set(re.findall(r'#\("([a-z_]+)", ', text))
    names |= set(re.findall(r'sampled(?:Block|Head) "([a-z_]+)"', text))
    chosen = r'format "[^"]*\\"%\\": [^(]*\(if [^)]* then "([a-z_]+)" else "([a-z_]+)"\)'
    for a, b in re.findall(chosen, text):
        names |= {a, b}
    return names


def test_every_field_of_the_shipped_samples_is_one_the_script_writes():
    for path in (SAMPLE, RIG_SAMPLE, V4_SAMPLE):
        with open(path, encoding="utf-8") as fh:
            sample = json.load(fh)
        missing = _keys(sample) - _script_fields(EXPORTER)
        assert not missing, f"{path}: fields the exporter never writes: {sorted(missing)}"


def test_the_script_writes_every_part_of_version_3():
    """Children with local transforms and inheritance, both lists, the Look-At constraint and
    the legacy LookAt controller as data (issue: the exporter writes version 3)."""
    fields = _script_fields(EXPORTER)
    assert {"local_transform", "inherit", "move", "rotate", "scale", "position_list", "layers",
            "average", "rotation_list", "look_at", "targets", "node", "target_axis",
            "target_axis_flip", "upnode", "up_control", "upnode_axis", "source_up_axis",
            "source_up_axis_flip", "relative_offset", "orientation_offset", "look_at_controller",
            "target", "use_target_as_up", "roll", "position", "rotation", "reference"} <= fields


def test_the_script_writes_every_part_of_version_4():
    """Anchors in place of the constants 3ds Max hides, and a camera's own reference values
    (scene-format.md, Version 4)."""
    with open(EXPORTER, encoding="utf-8") as fh:
        text = fh.read()
    fields = _script_fields(EXPORTER)
    assert {"anchors", "time", "transform", "relative_offset", "base_position", "orientation_offset",
            "fov", "aspect", "near", "far", "times", "transforms"} <= fields
    for member in ("relative_offset", "base_position"):
        assert f'\\"{member}\\": \\"anchor\\"' in text
    assert '\\"%\\": \\"anchor\\"}" (if la.relative then "relative_offset" else "orientation_offset")' in text
    assert 'exporterName = "maxpath_export.ms 4.0"' in text


def _anchored(tree, at=""):
    """(JSON pointer, value) of every "anchor" in a tree."""
    if tree == "anchor":
        yield at
    elif isinstance(tree, dict):
        for k, v in tree.items():
            yield from _anchored(v, f"{at}/{k}")
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            yield from _anchored(v, f"{at}/{i}")


def test_the_v4_sample_follows_version_4():
    """samples/exporter_output_v4.json as scene-format.md "Version 4" has it: "anchor" only in
    the four fields that may hold one, at most one translation and one rotation unknown per
    object, anchors (frames in the range, Matrix3 transforms) wherever a field is "anchor", and a
    camera's reference values aligned with its times."""
    with open(V4_SAMPLE, encoding="utf-8") as fh:
        tree = json.load(fh)
    assert tree["maxpath"] == 4 and tree["source"]["exporter"] == "maxpath_export.ms 4.0"
    assert list(tree)[-2:] == ["source", "maxpath"]  # written last, as the streaming exporter does
    translation = re.compile(r"^(/path_constraint/relative_offset|/base_position|"
                             r"/position_list/layers/\d+/(path_constraint/relative_offset|base_position))$")
    rotation = re.compile(r"^(/look_at|/rotation_list/layers/\d+/look_at)/"
                          r"(relative_offset|orientation_offset)$")
    start, end = tree["time"]["start"], tree["time"]["end"]
    kinds = set()
    for obj in tree["objects"]:
        found = list(_anchored(obj))
        t = [p for p in found if translation.match(p)]
        r = [p for p in found if rotation.match(p)]
        assert sorted(t + r) == sorted(found), \
            f"{obj['name']}: anchors in fields that may not hold one: {found}"
        assert len(t) <= 1 and len(r) <= 1, obj["name"]
        for p in r:  # relative_offset with Keep Initial Offset, orientation_offset without
            la = obj["look_at"] if p.startswith("/look_at") else None
            if la is not None:
                assert ("relative_offset" in p) == la["relative"]
        for p in t:
            if p.endswith("relative_offset"):
                assert obj["path_constraint"]["relative"] is True
        if found:
            assert obj["anchors"], obj["name"]
            for a in obj["anchors"]:
                assert start <= a["time"] <= end
                assert len(a["transform"]) == 4 and all(len(row) == 3 for row in a["transform"])
            kinds.update("translation" if p in t else "rotation" for p in found)
        cam = obj.get("camera")
        if cam is not None:
            ref = obj["reference"]
            for field in ("fov", "aspect", "near", "far"):
                assert len(ref[field]) == len(ref["times"]), field
            assert min(ref["fov"]) > 0 and max(ref["fov"]) < 180
    assert kinds == {"translation", "rotation"}
    # the crate's base position is anchored where every weight is 0, as the exporter picks it
    (crate,) = [o for o in tree["objects"] if o["name"] == "Crate"]
    assert [a["time"] for a in crate["anchors"]] == [20]


def test_the_v4_sample_solves_to_its_constants_bakes_and_verifies(tmp_path):
    """maxpath reads the v4 sample as the exporter writes it, solves each anchored constant back
    to the one the scene was made with, and matches its reference blocks (transforms and the
    camera's own values)."""
    r = run("info", V4_SAMPLE)
    assert r.exit_code == 0, r.output
    assert "path_constraint/relative_offset = [0, 40, 5], solved from the anchor at 0" in r.output
    assert "base_position = [150, -60, 0], solved from the anchor at 20" in r.output
    assert re.search(r"look_at/relative_offset = \[[-0-9.e]+, [-0-9.e]+, 0\.17364817\d*, 0\.98480775\d*\], "
                     r"solved from the anchor at 0", r.output), r.output
    r = run("verify", V4_SAMPLE)
    assert r.exit_code == 0, r.output
    assert "same within tolerance" in r.output
    for field in ("fov", "aspect", "near", "far"):
        assert f"Dolly camera: camera {field}: 61 frames" in r.output
    out = tmp_path / "convoy.usda"
    r = run("bake", V4_SAMPLE, "-o", str(out))
    assert r.exit_code == 0, r.output
    assert out.exists()


def test_the_rig_sample_verifies_and_is_version_3():
    with open(RIG_SAMPLE, encoding="utf-8") as fh:
        tree = json.load(fh)
    assert tree["maxpath"] == 3 and tree["source"]["exporter"] == "maxpath_export.ms 3.0"
    r = run("verify", RIG_SAMPLE)
    assert r.exit_code == 0, r.output
    for name in ("Car", "Car wheel", "Chase aim", "Chase camera"):
        assert name in r.output


def test_the_shipped_sample_follows_the_scripts_rules():
    with open(SAMPLE, encoding="utf-8") as fh:
        sample = json.load(fh)
    assert sample["source"]["exporter"].startswith("maxpath_export.ms 3.")
    assert isinstance(sample["source"]["warnings"], list)
    for obj in sample["objects"]:
        curves = [obj["path_constraint"]["percent"]] + [p["weight"] for p in obj["path_constraint"]["paths"]]
        for c in curves:
            if not isinstance(c, dict) or c.get("type") != "bezier":
                continue
            keys = c["keys"]
            assert "in_tangent_length" not in keys[0] and "out_tangent_length" not in keys[-1]
            for k in keys:
                for side in ("in", "out"):
                    if f"{side}_tangent_length" in k:  # lengths only on custom tangents
                        assert k[f"{side}_tangent_type"] == "custom"
                        assert k[f"{side}_tangent_length"] >= 0
                assert k.get("free_handle", True) is True and k.get("constant_velocity", True) is True
            assert c.get("ort_before", "cycle") != "constant" and c.get("ort_after", "cycle") != "constant"
            assert "range" not in c or c["range"] != [keys[0]["time"], keys[-1]["time"]]
    assert loads_scene(json.dumps(sample).encode()).objects


def test_every_probe_the_selftest_names_is_explained():
    """The probes a case returns (#(objects, #("probe", ...)) or append probes "probe") are the
    ones ``maxpath verify`` knows how to explain."""
    with open(SELFTEST, encoding="utf-8") as fh:
        text = fh.read()
    probes = set()
    for group in re.findall(r'#\(#\([^)]*\), #\(([^)]*)\)\)', text):
        probes |= set(re.findall(r'"([a-z0-9_]+)"', group))
    probes |= set(re.findall(r'append probes "([a-z0-9_]+)"', text))
    assert len(probes) >= 12
    assert probes <= set(PROBES), sorted(probes - set(PROBES))


# --- what real exports contain ------------------------------------------------------------------

def test_non_ascii_names_quotes_escapes_and_the_export_summary_are_read():
    (name, _, tree), = [c for c in selftest_folder.cases() if c[0] == "names_non_ascii_and_duplicates"]
    tree["source"]["warnings"].append("control \u0001 and tab \t and quote \" survive")
    data = json.dumps(tree, ensure_ascii=False).encode("utf-8")
    scene = loads_scene(data)
    names = [o.name for o in scene.objects]
    assert names[0] == "Wagen " + selftest_folder.NON_ASCII + ' "7"' and "Dup (2)" in names
    assert scene.object("Dup (2)").path_constraint.paths[0].shape == "Track (2)"
    assert scene.source["warnings"][-1] == "control \u0001 and tab \t and quote \" survive"
    # the same with every non-ASCII character escaped, as a strict JSON writer might
    assert [o.name for o in loads_scene(json.dumps(tree).encode("ascii")).objects] == names


def test_a_scene_in_a_windows_code_page_is_refused_with_what_to_do(tmp_path):
    p = tmp_path / "old.json"
    p.write_bytes('{"maxpath": 1, "shapes": [], "objects": [{"name": "Wagen \u00c4"}]}'.encode("cp1252"))
    r = run("validate", str(p))
    assert r.exit_code == 2
    assert "not UTF-8 text (invalid byte 0xc4" in r.output and "exported again" in r.output


# --- maxpath verify FOLDER ----------------------------------------------------------------------

def test_a_selftest_folder_that_matches_passes_with_a_summary_and_a_report(tmp_path):
    names = selftest_folder.build(tmp_path / "st")
    report = tmp_path / "report.md"
    r = run("verify", str(tmp_path / "st"), "--report", str(report))
    assert r.exit_code == 0, r.output
    for name in names:
        assert name in r.output
    assert f"{len(names)} passed, 0 failed, 0 not readable" in r.output
    text = report.read_text(encoding="utf-8")
    assert "3ds Max 2025 (release 27000)" in text and "maxpath " in text
    assert "## Diagnosis" not in text
    # the exporter's own summary travels with the report
    assert "two or more nodes are called Dup: one of them is written as Dup (2)" in text


def test_a_wrong_tangent_factor_is_named_as_the_likely_cause(tmp_path):
    selftest_folder.build(tmp_path / "st", mistake=selftest_folder.wrong_tangent_factor)
    r = run("verify", str(tmp_path / "st"))
    assert r.exit_code == 1
    lines = r.output.splitlines()
    (tangent,) = [line for line in lines if line.startswith("tangent_factor:")]
    assert "every other case passes: the likely cause is ticks per frame: Bezier tangents" in tangent
    # percent scaling is probed by a linear case that passes: not blamed
    (percent,) = [line for line in lines if line.startswith("percent_scale:")]
    assert "2 of 3 cases probing it fail" in percent and "likely cause" not in percent
    assert re.search(r"bezier_smooth\s+fail", r.output) and re.search(r"line_linear\s+pass", r.output)


def test_a_wrong_tangent_dimension_is_named_apart_from_the_ticks_per_frame(tmp_path):
    """Percent tangents off by the track's dimension fail the percent cases only: the unitless
    bank-amount case passes, so the diagnosis names the dimension, not the ticks per frame."""
    selftest_folder.build(tmp_path / "st", mistake=selftest_folder.wrong_tangent_dimension)
    lines = run("verify", str(tmp_path / "st")).output.splitlines()
    (dimension,) = [line for line in lines if line.startswith("tangent_dimension:")]
    assert "the likely cause is tangent dimension" in dimension
    (factor,) = [line for line in lines if line.startswith("tangent_factor:")]
    assert "2 of 3 cases probing it fail" in factor and "likely cause" not in factor


def test_a_wrong_ticks_per_frame_is_not_blamed_on_the_dimension(tmp_path):
    selftest_folder.build(tmp_path / "st", mistake=selftest_folder.wrong_tangent_factor)
    lines = run("verify", str(tmp_path / "st")).output.splitlines()
    (factor,) = [line for line in lines if line.startswith("tangent_factor:")]
    assert "the likely cause is ticks per frame" in factor
    (dimension,) = [line for line in lines if line.startswith("tangent_dimension:")]
    assert "explained by tangent_factor" in dimension


def test_a_wrong_inheritance_sense_points_at_the_flags(tmp_path):
    selftest_folder.build(tmp_path / "st", mistake=selftest_folder.wrong_inheritance_sense)
    r = run("verify", str(tmp_path / "st"))
    assert r.exit_code == 1
    (line,) = [x for x in r.output.splitlines() if x.startswith("inherit_flags:")]
    assert "likely cause" in line
    assert "measured in 3ds Max: getInheritanceFlags: a set bit means: inherited" in r.output


def test_a_refusal_case_passes_when_the_export_refused(tmp_path):
    selftest_folder.build(tmp_path / "st")
    r = run("verify", str(tmp_path / "st"), "--json")
    doc = json.loads(r.output)
    (case,) = [c for c in doc["scenes"] if c["case"] == "nurbs_path_refused"]
    assert case["status"] == "pass" and doc["ok"]
    assert "refused by the exporter, as it must be" in run("verify", str(tmp_path / "st")).output


def test_a_refusal_shows_the_reason_the_selftest_recorded(tmp_path):
    selftest_folder.build(tmp_path / "st")
    manifest = tmp_path / "st" / "selftest.json"
    doc = json.loads(manifest.read_text(encoding="utf-8"))
    (case,) = [c for c in doc["cases"] if c["case"] == "nurbs_path_refused"]
    case["refusal"] = "shape mpst NURBS path (a path of mpst Box): a NURBS curve"
    manifest.write_text(json.dumps(doc), encoding="utf-8")
    out = run("verify", str(tmp_path / "st")).output
    (line,) = [x for x in out.splitlines() if x.startswith("nurbs_path_refused")]
    assert "as it must be (shape mpst NURBS path (a path of mpst Box): a NURBS curve)" in line


def test_a_case_written_beyond_its_scope_fails_saying_so(tmp_path):
    selftest_folder.build(tmp_path / "st")
    manifest = tmp_path / "st" / "selftest.json"
    doc = json.loads(manifest.read_text(encoding="utf-8"))
    doc["cases"][0]["in_scope"] = False
    doc["cases"][1]["in_scope"] = True
    manifest.write_text(json.dumps(doc), encoding="utf-8")
    r = run("verify", str(tmp_path / "st"))
    assert r.exit_code == 1
    first, second = doc["cases"][0]["case"], doc["cases"][1]["case"]
    assert f"{first}: the export wrote a node it was not given nor a descendant of one (scope)" in r.output
    assert re.search(rf"{first}\s+fail", r.output) and re.search(rf"{second}\s+pass", r.output)


def test_a_scope_flag_that_is_not_a_boolean_is_refused_at_its_place(tmp_path):
    selftest_folder.build(tmp_path / "st")
    manifest = tmp_path / "st" / "selftest.json"
    doc = json.loads(manifest.read_text(encoding="utf-8"))
    doc["cases"][2]["in_scope"] = "yes"
    manifest.write_text(json.dumps(doc), encoding="utf-8")
    r = run("verify", str(tmp_path / "st"))
    assert r.exit_code == 2 and "/cases/2/in_scope" in r.output and "true or false" in r.output


def test_a_wrong_base_position_points_at_the_base_position_measurement(tmp_path):
    selftest_folder.build(tmp_path / "st", mistake=selftest_folder.wrong_base_position)
    result = verify_paths([str(tmp_path / "st")])
    assert not result.ok
    assert any(d.startswith("base_position:") and "likely cause" in d for d in result.diagnosis())
    fails = [c.case for c in result.checks if c.status == "fail"]
    assert fails == ["base_position"]


def test_a_changed_scene_an_absent_case_and_an_unreadable_file_are_each_reported(tmp_path):
    selftest_folder.build(tmp_path / "st", untouched={"bezier_smooth": False}, absent=["bezier_custom"],
                          garbage=["line_linear"])
    report = tmp_path / "r.md"
    r = run("verify", str(tmp_path / "st"), "--report", str(report))
    assert r.exit_code == 2  # a scene could not be read
    assert "bezier_smooth: the export changed the scene (it must not)" in r.output
    assert re.search(r"bezier_custom\s+absent", r.output)
    assert re.search(r"line_linear\s+error .*not valid JSON", r.output)
    assert report.exists() and "line_linear" in report.read_text(encoding="utf-8")


def test_verify_json_and_plain_folders_of_exports(tmp_path):
    selftest_folder.build(tmp_path / "st")
    r = run("verify", str(tmp_path / "st"), "--json")
    doc = json.loads(r.output)
    assert doc["ok"] and doc["counts"]["pass"] == len(doc["scenes"])
    assert all(s["status"] == "pass" and s["probes"] for s in doc["scenes"])
    # a plain folder (no manifest): every scene with a reference block, the others skipped
    plain = tmp_path / "plain"
    plain.mkdir()
    for f in ("bezier_smooth.json", "line_linear.json"):
        (plain / f).write_bytes((tmp_path / "st" / f).read_bytes())
    (plain / "no_reference.json").write_text(json.dumps(selftest_folder.cases()[0][2]))
    r = run("verify", str(plain))
    assert r.exit_code == 0 and "no reference block: nothing to verify" in r.output
    assert "2 passed, 0 failed, 0 not readable, 1 without a reference block" in r.output


def test_the_report_never_overwrites_a_scene(tmp_path):
    selftest_folder.build(tmp_path / "st")
    target = tmp_path / "st" / "line_linear.json"
    before = target.read_bytes()
    r = run("verify", str(target), "--report", str(target))
    assert r.exit_code == 2 and "refusing to overwrite an input" in r.output
    assert target.read_bytes() == before


def test_info_shows_the_exporters_own_warnings():
    r = run("info", SAMPLE)
    assert r.exit_code == 0
    lines = r.output.splitlines()
    i = lines.index("the exporter's warnings (1):")
    assert lines[i + 1].strip() == "Box001: path 2 has been deleted: left out"
    assert not any(line.startswith("source:") and "warnings" in line for line in lines)


def test_the_sample_selftest_folder_verifies_as_the_docs_say(tmp_path):
    """samples/selftest (tools/make_samples.py) holds every case the self-test builds; verify
    passes it with a report, and batch and validate pass over its manifest."""
    folder = os.path.join(ROOT, "samples", "selftest")
    with open(os.path.join(folder, "selftest.json"), encoding="utf-8") as fh:
        shipped = json.load(fh)
    assert [c["case"] for c in shipped["cases"]] == [n for n, _, _ in selftest_folder.cases()] + [
        "nurbs_path_refused"]
    assert "without 3ds Max" in shipped["application"]
    r = CliRunner().invoke(main, ["verify", folder, "--report", str(tmp_path / "r.md")])
    assert r.exit_code == 0, r.output
    assert f"{len(shipped['cases'])} passed, 0 failed" in r.stdout
    assert (tmp_path / "r.md").exists()
    r = CliRunner().invoke(main, ["validate", folder])
    assert r.exit_code == 0 and "selftest.json" not in r.stderr, r.stderr
    r = CliRunner().invoke(main, ["verify", folder, "--report", os.path.join(folder, "selftest.json")])
    assert r.exit_code == 2 and "refusing to overwrite" in r.stderr
