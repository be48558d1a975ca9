# Sourced by .ci/demo and .ci/run: a Python venv with the pinned packages and the study
# package (studies/, editable), then the release library and target/fmu/PointMassImpact.fmu.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
VENV="$ROOT/.venv"
stamp="$(cat fmpy_tests/requirements.txt studies/pyproject.toml)"
if [ ! -x "$VENV/bin/python" ] || [ "$stamp" != "$(cat "$VENV/.requirements" 2>/dev/null)" ]; then
    echo "== setting up $VENV (pinned: fmpy_tests/requirements.txt; studies/ editable)"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet --disable-pip-version-check -r fmpy_tests/requirements.txt
    "$VENV/bin/pip" install --quiet --disable-pip-version-check --no-deps -e studies
    printf '%s' "$stamp" > "$VENV/.requirements"
fi
echo "== building the FMU"
cargo build --release --locked --quiet
target/release/package_fmu
