"""The build step that pyproject.toml cannot declare: the script of the page ``maxpath view``
writes. three.js and the KHR_animation_pointer plugin come from npm (viewer/package-lock.json
pins them: ``npm ci``) and are bundled with the page's own code (viewer/src) by esbuild into
maxpath/view/assets, which the package ships as data. Needs node and npm; nothing is fetched
when the bundle is already built from these very sources."""
import importlib.util
import os
import shutil
import subprocess

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = os.path.dirname(os.path.abspath(__file__))
VIEWER = os.path.join(ROOT, "viewer")


def _bundle_module():
    spec = importlib.util.spec_from_file_location("_maxpath_view_bundle",
                                                  os.path.join(ROOT, "maxpath", "view", "bundle.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def build_viewer():
    bundle = _bundle_module()
    digest = bundle.inputs_digest(VIEWER)
    if bundle.built_digest() == digest:
        return
    npm, node = shutil.which("npm"), shutil.which("node")
    if not npm or not node:
        raise SystemExit("building maxpath needs node and npm: they bundle three.js into the page "
                         "`maxpath view` writes (https://nodejs.org, or your system's nodejs and npm)")
    subprocess.run([npm, "ci", "--no-audit", "--no-fund", "--loglevel=error"], cwd=VIEWER, check=True)
    subprocess.run([node, "build.mjs", bundle.ASSETS, digest], cwd=VIEWER, check=True)


class BuildPy(build_py):
    def run(self):
        build_viewer()
        super().run()
        if not getattr(self, "editable_mode", False):  # the wheel's copy of the assets
            bundle = _bundle_module()
            target = os.path.join(self.build_lib, "maxpath", "view", "assets")
            os.makedirs(target, exist_ok=True)
            for name in (bundle.SCRIPT, bundle.LICENSES):
                shutil.copyfile(os.path.join(bundle.ASSETS, name), os.path.join(target, name))


setup(cmdclass={"build_py": BuildPy})
