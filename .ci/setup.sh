# Sourced by .ci/demo and .ci/run: a Python venv with the pinned packages and the study
# package (studies/, editable), then the release library and target/fmu/PointMassImpact.fmu.
# The shipped library is built against glibc 2.17 (the manylinux2014 floor) with
# cargo-zigbuild and zig from the venv; where they cannot be had, the plain build is
# packaged instead (it needs the build machine's glibc) and a warning says so.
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
GLIBC_TARGET=x86_64-unknown-linux-gnu.2.17
if [ -x "$VENV/bin/cargo-zigbuild" ] && PATH="$VENV/bin:$PATH" cargo zigbuild --release --locked --quiet --lib --target "$GLIBC_TARGET"; then
    target/release/package_fmu --library target/x86_64-unknown-linux-gnu/release/libpoint_mass_impact.so
else
    echo "warning: cargo-zigbuild unavailable: packaging the plain build (needs this machine's glibc)" >&2
    target/release/package_fmu
fi
