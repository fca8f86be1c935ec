#!/usr/bin/env bash
# The whole test suite from a fresh clone: installs maxpath with its test extras (its build bundles
# three.js into `maxpath view`'s page: viewer/, node and npm), the npm glTF clients (Khronos
# validator, three.js, playwright-core) from the lockfile and Chromium where it can, then lints
# and type-checks the package and runs pytest on both cores.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check -e ".[test,preview]"
npm ci --prefix tests/js --no-audit --no-fund --loglevel=error
# headless Chromium plays the pages `maxpath view` writes (tests/test_view_browser.py, which
# skips, saying why, where there is none): installed where this runs as root on Debian (CI)
if ! command -v chromium >/dev/null 2>&1 && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null) \
    || echo "scripts/test.sh: could not install chromium: the browser tests will be skipped" >&2
fi
# --- the farm test's scheduler (tests/test_farm_slurm.py): a single-node Slurm from the
# distribution's packages, installed where this runs as root with apt-get (Debian, Ubuntu).
# Elsewhere, or when the install fails, that test is skipped and says why.
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null \
        && ! { [ -x /usr/sbin/slurmctld ] && [ -x /usr/sbin/slurmd ] && command -v sbatch >/dev/null \
               && [ -x /usr/sbin/munged ]; }; then
    made_policy=""
    if [ ! -e /usr/sbin/policy-rc.d ]; then  # the packages' scripts do not start the daemons
        printf '#!/bin/sh\nexit 101\n' > /usr/sbin/policy-rc.d && chmod +x /usr/sbin/policy-rc.d
        made_policy=1
    fi
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
        --no-install-recommends slurmctld slurmd slurm-client munge; } >/dev/null 2>&1 \
        || echo "scripts/test.sh: Slurm could not be installed: the farm test will be skipped" >&2
    if [ -n "$made_policy" ]; then rm -f /usr/sbin/policy-rc.d; fi
fi
# --- end of the farm test's scheduler
python3 -m ruff check .                # lint the whole repository (pyproject.toml [tool.ruff]; tests/js excluded)
python3 -m mypy                        # types (pyproject.toml [tool.mypy])
python3 -m pytest -n 2 "$@"
