# Sourced by .ci/demo and .ci/run: a Python venv with the pinned packages and the study
# package (python/, editable), then the release libraries and target/fmu/PointMassImpact.fmu
# (FMI 2.0) and target/fmu/PointMassImpact-fmi3.fmu (FMI 3.0).
# The shipped library is built against glibc 2.17 (the manylinux2014 floor) with
# cargo-zigbuild and zig from the venv; where they cannot be had, the plain build is
# packaged instead (it needs the build machine's glibc) and a warning says so.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
VENV="$ROOT/.venv"
# The stamp names the package's folder too: a venv made when it was studies/ is remade.
stamp="$(cat fmpy_tests/requirements.txt python/pyproject.toml; echo "editable: python/")"
if [ ! -x "$VENV/bin/python" ] || [ "$stamp" != "$(cat "$VENV/.requirements" 2>/dev/null)" ]; then
    echo "== setting up $VENV (pinned: fmpy_tests/requirements.txt; python/ editable)"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet --disable-pip-version-check -r fmpy_tests/requirements.txt
    "$VENV/bin/pip" install --quiet --disable-pip-version-check --no-deps -e python
    printf '%s' "$stamp" > "$VENV/.requirements"
fi
echo "== building the FMUs (FMI 2.0 and FMI 3.0: one crate, built once per version)"
cargo build --release --locked --quiet
FMI3_DIR=target/fmi3
cargo build --release --locked --quiet --lib --features fmi3 --target-dir "$FMI3_DIR"
GLIBC_TARGET=x86_64-unknown-linux-gnu.2.17
if [ "$(uname -m)" != x86_64 ]; then
    echo "error: the host-only build packages x86_64 Linux binaries and needs an x86_64 Linux host" \
        "(this is $(uname -m)); bash .ci/build-all cross-builds every platform" >&2
    exit 2
fi
if [ -x "$VENV/bin/cargo-zigbuild" ] \
    && PATH="$VENV/bin:$PATH" cargo zigbuild --release --locked --quiet --lib --target "$GLIBC_TARGET" \
    && PATH="$VENV/bin:$PATH" cargo zigbuild --release --locked --quiet --lib --features fmi3 --target-dir "$FMI3_DIR" --target "$GLIBC_TARGET"; then
    target/release/package_fmu \
        --library target/x86_64-unknown-linux-gnu/release/libpoint_mass_impact.so \
        --fmi3-library "$FMI3_DIR/x86_64-unknown-linux-gnu/release/libpoint_mass_impact.so"
else
    echo "warning: cargo-zigbuild unavailable: packaging the plain builds (they need this machine's glibc)" >&2
    target/release/package_fmu
fi
# The study package finds the FMUs inside itself, as when installed from the wheel.
mkdir -p python/point_mass_impact/fmus
cp target/fmu/PointMassImpact.fmu target/fmu/PointMassImpact-fmi3.fmu python/point_mass_impact/fmus/
echo "== host-only FMUs: x86_64 Linux binaries only (bash .ci/build-all packages every platform;" \
    "it replaces these, and this script replaces its)"
