"""Every MAXScript file of the project parses (a public MAXScript grammar, run in Node; it
self-tests the parser first). It catches syntax, not meaning: the MAXScript itself is checked
line by line against the MAXScript reference when written."""
from __future__ import annotations

import glob
import os
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _checker():
    """The MAXScript checker: $MAXPATH_MXSCHECK, else shared/tools/mxscheck beside the clone or
    beside any folder above it (CI puts the clone next to ../shared), else beside the working
    folder."""
    env = os.environ.get("MAXPATH_MXSCHECK")
    if env:
        return env if env.endswith(".sh") else os.path.join(env, "run_tests.sh")
    starts = [ROOT, os.getcwd()]
    for start in starts:
        d = os.path.abspath(start)
        while True:
            candidate = os.path.join(d, "shared", "tools", "mxscheck", "run_tests.sh")
            if os.path.exists(candidate):
                return candidate
            up = os.path.dirname(d)
            if up == d:
                break
            d = up
    return os.path.join(os.path.dirname(ROOT), "shared", "tools", "mxscheck", "run_tests.sh")


CHECKER = _checker()
SCRIPTS = sorted(glob.glob(os.path.join(ROOT, "exporters", "**", "*.ms"), recursive=True)
                 + glob.glob(os.path.join(ROOT, "exporters", "**", "*.mcr"), recursive=True))


@pytest.mark.skipif(shutil.which("node") is None or shutil.which("npm") is None,
                    reason="the MAXScript checker runs in Node: node and npm are not installed")
@pytest.mark.skipif(not os.path.exists(CHECKER),
                    reason="the MAXScript checker (shared/tools/mxscheck beside the clone) is not there")
def test_every_maxscript_file_parses():
    assert SCRIPTS
    out = subprocess.run(["bash", CHECKER, *SCRIPTS], capture_output=True, text=True, timeout=600,
                         check=False)
    assert out.returncode == 0, out.stdout + out.stderr
    for script in SCRIPTS:
        assert f"{script}: OK" in out.stdout
