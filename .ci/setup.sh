# Sourced by .ci/demo and .ci/run: a Python venv with the pinned packages, then the
# release library and target/fmu/PointMassImpact.fmu.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
VENV="$ROOT/.venv"
if [ ! -x "$VENV/bin/python" ] || ! cmp -s fmpy_tests/requirements.txt "$VENV/.requirements"; then
    echo "== setting up $VENV (pinned: fmpy_tests/requirements.txt)"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet --disable-pip-version-check -r fmpy_tests/requirements.txt
    cp fmpy_tests/requirements.txt "$VENV/.requirements"
fi
echo "== building the FMU"
cargo build --release --locked --quiet
target/release/package_fmu
