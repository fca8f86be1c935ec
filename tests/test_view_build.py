"""`pip install .` on a fresh machine gives a working `maxpath view`: a wheel built from a clean
copy of the repository's files (no node_modules, no built page script) bundles three.js from npm
(viewer/package-lock.json) and ships it, with its licence, and the page it writes works."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile

import pytest

from maxpath.view import bundle

ROOT = os.path.dirname(os.path.dirname(__file__))


@pytest.mark.skipif(os.environ.get("MAXPATH_HYPOTHESIS") != "ci" and not os.environ.get("MAXPATH_BUILD_TEST"),
                    reason="builds a wheel from a clean copy (a minute): the CI profile runs it "
                           "(MAXPATH_HYPOTHESIS=ci), or MAXPATH_BUILD_TEST=1")
@pytest.mark.skipif(shutil.which("git") is None or not os.path.exists(os.path.join(ROOT, ".git")),
                    reason="needs a git checkout (its list of files)")
def test_a_wheel_from_a_clean_copy_ships_the_page_script(tmp_path):
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    src = tmp_path / "src"
    for name in filter(None, listed.decode().split("\0")):
        if not os.path.isfile(os.path.join(ROOT, name)):
            continue  # removed in the work tree
        os.makedirs(src / os.path.dirname(name), exist_ok=True)
        shutil.copyfile(os.path.join(ROOT, name), src / name)
    assert not (src / "maxpath" / "view" / "assets").exists()
    dist = tmp_path / "dist"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet",
                        "--disable-pip-version-check",
                        "-w", str(dist), str(src)], capture_output=True, text=True, timeout=900, check=False)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    (wheel,) = dist.glob("maxpath-*.whl")
    with zipfile.ZipFile(wheel) as z:
        script = z.read("maxpath/view/assets/viewer.js").decode("utf-8")
        licences = z.read("maxpath/view/assets/LICENSES.txt").decode("utf-8")
        z.extractall(tmp_path / "site")
    assert script.startswith(f"/* maxpath view {bundle.inputs_digest(str(src / 'viewer'))} ")
    assert "three.js 0.187.0" in licences and "MIT License" in licences
    # the installed wheel's maxpath (first on the path) writes a page with it
    page = tmp_path / "q.html"
    env = dict(os.environ, PYTHONPATH=str(tmp_path / "site"))
    r = subprocess.run([sys.executable, "-c", "import maxpath.view.bundle as b, sys; print(b.ASSETS); "
                        "from maxpath.cli import main; sys.exit(main(sys.argv[1:]))", "view",
                        os.path.join(ROOT, "samples", "quickstart.json"), "-o", str(page)],
                       capture_output=True, text=True, env=env, timeout=300, cwd=str(tmp_path), check=False)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().startswith(str(tmp_path / "site"))
    assert script in page.read_text("utf-8")
