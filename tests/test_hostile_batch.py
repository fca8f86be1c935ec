"""Hostile batch reports and shard specs (issue 35, classes 2, 3, 4 and 10): batch-merge checks
its reports' shapes as scenes and manifests are checked, is linear in their entries, counts a
split's missing shards without listing them; --shard takes ASCII digits and a bounded count."""
from __future__ import annotations

import json
import time

import pytest
from click.testing import CliRunner

from maxpath.batch_merge import merge_reports
from maxpath.cli import main
from maxpath.errors import UsageError
from maxpath.shards import MAX_SHARDS, Shard


def cli(*args):
    r = CliRunner().invoke(main, [str(a) for a in args])
    return r.exit_code, r.stderr


def one_line(code_err, *fragments):
    code, err = code_err
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("maxpath: error: "), err[-2000:]
    assert "internal error" not in lines[0] and len(lines[0]) < 1000, lines[0][:2000]
    for f in fragments:
        assert f in lines[0], lines[0]


def job(output, status="converted", **extra):
    return {"source": f"{output}.json", "output": output, "status": status, "message": "",
            "seconds": 0.1, "warnings": [], "codes": [], "note": "", **extra}


def report(jobs, shard=None, **extra):
    doc = {"converted": 0, "skipped": 0, "failed": 0, "not_tried": 0, "renamed": [], "warnings": 0,
           "orphans": [], "pruned": [], "jobs": jobs, **extra}
    if shard:
        doc["shard"] = {"index": shard[0], "count": shard[1]}
    return doc


# --- class 3: a report's shape is checked, field by field ---------------------------------------

@pytest.mark.parametrize("doc, expected", [
    (report([job("a")], shard=(True, 2)), "/shard: expected an integer index and count"),
    (report([job("a")], shard=(1, 2.0)), "/shard: expected an integer index and count"),
    (report([job("a")], shard=(3, 2)), "/shard: expected an index from 1 to the count (2), got 3"),
    (report([job("a")], shard=(1, 10 ** 12)), "/shard: expected a count from 1 to 1,000,000"),
    ({**report([job("a")]), "shard": "1/2"},
     "/shard: expected an object with an index and a count, got a string"),
    (report([job("a")], converted="3"), "/converted: expected a count (an integer >= 0), got a string"),
    (report([job("a")], warnings=-1), "/warnings: expected a count"),
    (report([job("a"), 7]), "/jobs/1: expected an object, got a number"),
    (report([job(["a"])]), "/jobs/0/output: expected a string, got an array"),
    (report([job("a", status="done")]), "/jobs/0/status: expected one of converted, skipped, failed, "
                                        "not tried, got 'done'"),
    (report([job("a", status=None)]), "/jobs/0/status: expected one of"),
    (report([job("a", warnings="w")]), "/jobs/0/warnings: expected an array of strings, got a string"),
    (report([job("a", codes=[1])]), "/jobs/0/codes/0: expected a string, got a number"),
    (report([job("a", seconds=True)]), "/jobs/0/seconds: expected a number, got a boolean"),
    (report([job("a", note={})]), "/jobs/0/note: expected a string, got an object"),
    (report([job("a")], renamed={"why": "x"}), "/renamed: expected an array, got an object"),
    (report([job("a")], renamed=[{"why": "x", "sources": "a.json", "outputs": []}]),
     "/renamed/0/sources: expected an array of strings, got a string"),
    (report([job("a")], renamed=[{"sources": [], "outputs": []}]),
     "/renamed/0/why: expected a string, got null"),
    (report([job("a")], renamed=[{"why": "x", "sources": ["a", "b"], "outputs": ["a"]}]),
     "/renamed/0: expected as many sources as outputs, got 2 and 1"),
    (report([job("a")], orphans=["a"]), "/orphans/0: expected an object, got a string"),
    (report([job("a")], orphans=[{"output": "a", "source": 3}]), "/orphans/0/source: expected a string"),
    (report([job("a")], pruned=[None]), "/pruned/0: expected a string, got null"),
    ([], "not a maxpath batch report"),
])
def test_a_report_of_the_wrong_shape_is_refused_naming_the_field(tmp_path, doc, expected):
    path = tmp_path / "r.json"
    path.write_text(json.dumps(doc))
    one_line(cli("batch-merge", path, "-o", tmp_path / "m.json"), f"{path}: {expected}")
    assert not (tmp_path / "m.json").exists()


def test_one_output_spelled_two_ways_is_in_two_reports():
    docs = [("1.json", report([job("out/x/a.usda")], shard=(1, 2))),
            ("2.json", report([job("out/./x//a.usda")], shard=(2, 2)))]
    with pytest.raises(UsageError, match=r"2.json: 'out/./x//a.usda' is also in 1.json"):
        merge_reports(docs)
    with pytest.raises(UsageError, match="is twice in that report"):
        merge_reports([("1.json", report([job("a.usda"), job("./a.usda")]))])


def test_a_valid_report_merges_as_before():
    docs = [("1.json", report([job("b"), job("a", "failed")], shard=(1, 2), pruned=["p"],
                              orphans=[{"output": "p", "source": "s"}, {"output": "q", "source": "t"}],
                              renamed=[{"why": "w", "sources": ["x"], "outputs": ["y"]}])),
            ("2.json", report([job("c", warnings=["w1", "w2"])], shard=(2, 2), pruned=["p"],
                              renamed=[{"why": "w", "sources": ["x"], "outputs": ["y"]}]))]
    m = merge_reports(docs)
    assert [j["output"] for j in m["jobs"]] == ["a", "b", "c"]
    assert (m["converted"], m["failed"], m["warnings"]) == (2, 1, 2)
    assert m["pruned"] == ["p"] and m["orphans"] == [{"output": "q", "source": "t"}]
    assert m["renamed"] == [{"why": "w", "sources": ["x"], "outputs": ["y"]}]
    assert m["merged_from"] == ["1.json", "2.json"]


# --- class 2: linear in the pruned, renamed and orphaned entries --------------------------------

def test_merging_reports_with_a_hundred_thousand_entries_each_is_linear():
    n = 50_000

    def big(k):
        return report([job(f"o/{k}.usda")], shard=(k, 2),
                      pruned=[f"p{k}/{i}" for i in range(n)],
                      orphans=[{"output": f"q{k}/{i}", "source": "s"} for i in range(n)],
                      renamed=[{"why": f"w{i}", "sources": [f"s{i}"], "outputs": [f"o{i}"]}
                               for i in range(n)])
    docs = [("1.json", big(1)), ("2.json", big(2))]
    t0 = time.perf_counter()
    m = merge_reports(docs)
    assert time.perf_counter() - t0 < 20  # quadratic: 10^10 comparisons, never finishes
    assert (len(m["pruned"]), len(m["orphans"]), len(m["renamed"])) == (2 * n, 2 * n, n)


# --- class 4: huge counts are bounded and counted, never enumerated -----------------------------

def test_missing_shards_are_counted_not_listed():
    docs = [("3.json", report([job("a")], shard=(3, MAX_SHARDS)))]
    with pytest.raises(UsageError) as e:
        merge_reports(docs)
    text = str(e.value)
    assert "shards 1/1000000, 2/1000000, 4/1000000" in text and "and 999,987 more missing" in text
    assert len(text) < 400
    with pytest.raises(UsageError, match=r"batch-merge: shard 2/2 missing: its report was not given"):
        merge_reports([("1.json", report([job("a")], shard=(1, 2)))])


# --- class 10 and 4: --shard spelled with ASCII digits, N bounded -------------------------------

@pytest.mark.parametrize("text, expected", [
    ("\uff11/\uff12", "expected K/N"),             # fullwidth digits
    ("\u0663/\u0663", "expected K/N"),             # Arabic-Indic digits
    ("1\u00a0/2", "expected K/N"),                 # a no-break space
    ("1/" + "1" + "0" * 20, "at most 1,000,000 shards"),
    ("1/1000001", "at most 1,000,000 shards"),
    ("2/" + "9" * 100_000, "at most 1,000,000 shards"),
    ("00003/2", "expected K/N"),
    ("0/0", "expected K/N"),
])
def test_a_shard_is_ascii_digits_with_a_bounded_count(tmp_path, text, expected):
    with pytest.raises(UsageError, match=expected) as e:
        Shard.parse(text)
    assert len(str(e.value)) < 300
    one_line(cli("batch", tmp_path, "-o", tmp_path / "o", "--format", "usda", "--shard", text),
             "--shard", expected)
    assert not (tmp_path / "o").exists()


def test_good_shards_still_parse_and_deal_round_robin():
    assert Shard.parse(" 0003 / 8 ") == Shard(3, 8)
    assert Shard.parse(f"{MAX_SHARDS}/{MAX_SHARDS}") == Shard(MAX_SHARDS, MAX_SHARDS)

    class J:
        def __init__(self, o):
            self.output = o
    jobs = [J(f"o/{i:02d}") for i in range(10)]
    assert [j.output for j in Shard(2, 3).select(jobs, "o")] == ["o/01", "o/04", "o/07"]
