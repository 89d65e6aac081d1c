#!/usr/bin/env bash
# Adds Intel MKL's PARDISO (pypardiso, pinned) to the scikit-fem venv, for
# the side-by-side timing run of docs/crosscheck.md §4
# (scripts/peers_timing.sh). Not part of the test run: MKL is a 300 MB
# download and no test needs it. Idempotent.
set -euo pipefail
cd "$(dirname "$0")/../.."
bash scripts/skfem/setup.sh
venv=target/venv-skfem
if "$venv/bin/python" -c "import pypardiso" 2>/dev/null; then
  echo "setup-pardiso: pypardiso present"
  exit 0
fi
"$venv/bin/python" -m pip install -q --disable-pip-version-check pypardiso==0.4.7 mkl==2026.2.2
"$venv/bin/python" -c "import pypardiso; print('setup-pardiso: pypardiso', pypardiso.__version__ if hasattr(pypardiso, '__version__') else '0.4.7')"
