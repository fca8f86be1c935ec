"""A large evaluation keeps freed memory in the process (glibc), unless the user chose otherwise."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

GLIBC = (sys.platform.startswith("linux") and "CS_GNU_LIBC_VERSION" in os.confstr_names
         and bool(os.confstr("CS_GNU_LIBC_VERSION")))
needs_glibc = pytest.mark.skipif(not GLIBC, reason="glibc's malloc thresholds only")

# allocate and free a few megabytes 200 times, as chunks of an evaluation do; count page faults
CHURN = """
import json, resource, sys
import numpy as np
from maxpath.allocator import keep_freed_memory
tuned = keep_freed_memory() if sys.argv[1] == "tune" else False
def churn():
    a = [np.ones(40_000 * 3) for _ in range(12)]   # 12 temporaries of 0.96 MB, touched
    return sum(float(x[0]) for x in a)
churn()
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(200):
    churn()
print(json.dumps({"tuned": tuned, "faults": resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before}))
"""


def run(code, *args, **env):
    clean = {k: v for k, v in os.environ.items()
             if not k.startswith("MALLOC_") and k != "MAXPATH_MALLOC"}
    out = subprocess.run([sys.executable, "-c", code, *args], check=True, capture_output=True,
                         text=True, timeout=120, env={**clean, "PYTHONPATH": ROOT, **env})
    return json.loads(out.stdout.strip().splitlines()[-1])


@needs_glibc
def test_freed_temporaries_are_not_faulted_in_again():
    plain, kept = run(CHURN, "default"), run(CHURN, "tune")
    assert kept["tuned"] is True
    # glibc's defaults give the memory back and fault it in again (thousands of faults);
    # with the thresholds fixed, the churn reuses what it freed
    assert kept["faults"] < 200 <= plain["faults"], (plain, kept)


@pytest.mark.parametrize("env", [{"MAXPATH_MALLOC": "default"}, {"MALLOC_TRIM_THRESHOLD_": "131072"},
                                 {"MALLOC_MMAP_THRESHOLD_": "131072"}, {"MALLOC_TOP_PAD_": "0"}])
def test_the_users_choice_is_left_alone(env):
    assert run(CHURN, "tune", **env)["tuned"] is False


EVALUATE = """
import json, sys
import maxpath, maxpath.allocator as a
sys.path.insert(0, sys.argv[2])
from scenes import scene
from maxpath.readers import loads_scene
sc = loads_scene(json.dumps(scene("default", int(sys.argv[1]), 10)).encode())
maxpath.evaluate(sc)
print(json.dumps({"tuned": a._state["tuned"], "asked": a._state["done"]}))
"""


@needs_glibc
def test_only_a_large_evaluation_changes_the_allocator():
    bench = os.path.join(ROOT, "benchmarks")
    small = run(EVALUATE, "100", bench)          # 1,000 object-frames: the process is left alone
    large = run(EVALUATE, "30000", bench)        # 300,000
    assert small == {"tuned": False, "asked": False}
    assert large == {"tuned": True, "asked": True}
