"""The README's Slurm recipe on a real scheduler: a single-node Slurm cluster from the
distribution's packages (tests/slurm_cluster.py) runs the README's job array as written (three
tasks instead of sixteen, this machine's folders instead of /library and /baked), then the
README's batch-merge line; the outputs and the merged report are those of one batch on one
machine. Skipped, with the reason, where the scheduler cannot start."""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys

import pytest

import slurm_cluster

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
README = os.path.join(ROOT, "README.md")
SAMPLES = os.path.join(ROOT, "samples")
TASKS = 3


def readme_farm_recipe():
    """The README's job array script and its batch-merge line, as written."""
    with open(README, encoding="utf-8") as fh:
        text = fh.read()
    farm = text[text.index("## On a render farm"):]
    blocks = re.findall(r"```sh\n(.*?)```", farm, re.S)
    array = next(b for b in blocks if "#SBATCH --array" in b)
    merge = next(b for b in blocks if "maxpath batch-merge" in b)
    return array, merge


def on_this_farm(text: str, library: str, baked: str) -> str:
    """The README's text with this cluster's share count, cores and folders."""
    text = text.replace("/library/shots", library).replace("/baked", baked)
    text = text.replace("1-16", f"1-{TASKS}").replace("/16", f"/{TASKS}")
    return text.replace("--cpus-per-task=4", "--cpus-per-task=1")


def test_the_readme_recipe_is_what_this_test_runs():
    array, merge = readme_farm_recipe()
    assert array.startswith("#!/bin/bash\n#SBATCH --array=1-16\n#SBATCH --cpus-per-task=4\n")
    assert '--jobs "$SLURM_CPUS_PER_TASK"' in array and '--shard "$SLURM_ARRAY_TASK_ID/16"' in array
    script = on_this_farm(array, "/L", "/B")
    assert "16" not in script and "/library" not in script and "--cpus-per-task=1" in script
    assert "maxpath batch-merge /baked/reports/shard-*.json -o /baked/reports/shots.json" in merge


def _tree(folder):
    """Every file under ``folder`` but the batch records, by relative path: its bytes."""
    out = {}
    for root, _, names in os.walk(folder):
        for name in names:
            if name.startswith(".maxpath-batch"):
                continue
            path = os.path.join(root, name)
            with open(path, "rb") as fh:
                out[os.path.relpath(path, folder)] = fh.read()
    return out


def _timeless(report: dict) -> dict:
    """A report without what differs between any two runs: each job's seconds, and which
    reports a merged one came from."""
    doc = {k: v for k, v in report.items() if k != "merged_from"}
    doc["jobs"] = [{k: v for k, v in j.items() if k != "seconds"} for j in report["jobs"]]
    return doc


@pytest.fixture(scope="module")
def slurm():
    try:
        with slurm_cluster.cluster() as env:
            yield env
    except slurm_cluster.Unavailable as e:
        pytest.skip(f"no Slurm cluster here: {e}")


def test_the_readme_job_array_on_slurm_equals_one_machine(slurm, tmp_path):
    work = tmp_path / "farm"
    library = work / "library" / "shots"
    shutil.copytree(SAMPLES, library)
    bin_dir = os.path.dirname(shutil.which("maxpath") or sys.executable)
    env = dict(slurm, PATH=bin_dir + os.pathsep + slurm["PATH"])
    baked = work / "baked"
    # one machine, one batch, into the same folders (moved aside after)
    one = subprocess.run(["maxpath", "batch", str(library), "-o", str(baked / "shots"), "--format", "usdc",
                          "--report", str(baked / "reports" / "shots.json"), "-q"],
                         env=env, check=False, capture_output=True, text=True, timeout=300)
    assert one.returncode == 0, one.stderr
    scenes = len(json.loads((baked / "reports" / "shots.json").read_text())["jobs"])
    assert scenes >= 2 * TASKS  # every task has work
    os.rename(baked, work / "one-machine")
    array, merge = readme_farm_recipe()
    script = work / "shots.sh"
    script.write_text(on_this_farm(array, str(library), str(baked)))
    r = subprocess.run(["sbatch", "--wait", "--output", str(work / "task-%a.log"), str(script)],
                       env=env, check=False, capture_output=True, text=True, timeout=300, cwd=work)
    logs = {p.name: p.read_text() for p in work.glob("task-*.log")}
    assert r.returncode == 0, (r.stdout, r.stderr, logs)
    assert sorted(logs) == [f"task-{k}.log" for k in range(1, TASKS + 1)]
    for k in range(1, TASKS + 1):  # each task did its share, and said so
        assert f"(shard {k}/{TASKS} of {scenes} scenes)" in logs[f"task-{k}.log"], logs
    m = subprocess.run(["bash", "-c", on_this_farm(merge, str(library), str(baked))], env=env,
                       check=False, capture_output=True, text=True, timeout=120, cwd=work)
    assert m.returncode == 0, m.stderr
    farm_outputs, one_outputs = _tree(baked / "shots"), _tree(work / "one-machine" / "shots")
    assert len(one_outputs) == scenes and set(farm_outputs) == set(one_outputs)
    for name, data in one_outputs.items():
        assert farm_outputs[name] == data, f"{name} differs between the farm and one machine"
    records = sorted(p.name for p in (baked / "shots").iterdir() if p.name.startswith(".maxpath-batch"))
    assert records == [f".maxpath-batch.shard-{k}-of-{TASKS}.json" for k in range(1, TASKS + 1)]
    merged = json.loads((baked / "reports" / "shots.json").read_text())
    single = json.loads((work / "one-machine" / "reports" / "shots.json").read_text())
    assert merged["merged_from"] == [str(baked / "reports" / f"shard-{k}.json") for k in range(1, TASKS + 1)]
    assert _timeless(merged) == _timeless(single)
    # a second submission of the array finds everything up to date
    r = subprocess.run(["sbatch", "--wait", "--output", str(work / "again-%a.log"), str(script)],
                       env=env, check=False, capture_output=True, text=True, timeout=300, cwd=work)
    assert r.returncode == 0, r.stderr
    for k in range(1, TASKS + 1):
        assert "0 converted" in (work / f"again-{k}.log").read_text()
