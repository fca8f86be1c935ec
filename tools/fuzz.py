"""A longer fuzzing run of the loader and evaluator than the test suite's.

    python tools/fuzz.py [--examples 200000] [--seed N]

Runs tests/test_fuzz.py with more examples per strategy; a failure prints the smallest scene
hypothesis could shrink it to.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--examples", type=int, default=200_000)
    ap.add_argument("--seed", type=int, default=None)
    args = ap.parse_args()
    env = dict(os.environ, MAXPATH_FUZZ_EXAMPLES=str(args.examples))
    cmd = [sys.executable, "-m", "pytest", os.path.join(ROOT, "tests", "test_fuzz.py"), "-x", "-q",
           "-p", "no:cacheprovider"]
    if args.seed is not None:
        cmd.append(f"--hypothesis-seed={args.seed}")
    sys.exit(subprocess.call(cmd, env=env, cwd=ROOT))


if __name__ == "__main__":
    main()
