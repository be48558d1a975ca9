"""The study package as a wheel (`bash .ci/wheel`, which `.ci/run` runs): it carries both
FMUs with every platform, installs into a fresh venv and runs a study and `run_impacts`
from a folder outside the checkout, with neither Rust nor the repository on the path."""

import os
import pathlib
import subprocess
import sys
import zipfile

import pytest

from pmi import ROOT

WHEELS = ROOT / "target" / "wheels"


@pytest.fixture(scope="module")
def wheel():
    found = sorted(WHEELS.glob("point_mass_impact-*.whl"))
    if len(found) != 1:
        pytest.fail(f"expected one wheel in {WHEELS}, found {[p.name for p in found]}: bash .ci/wheel builds it")
    return found[0]


def test_the_wheel_carries_both_fmus_as_built(wheel):
    with zipfile.ZipFile(wheel) as z:
        for name in ("PointMassImpact.fmu", "PointMassImpact-fmi3.fmu"):
            assert z.read(f"point_mass_impact/fmus/{name}") == (ROOT / "target" / "fmu" / name).read_bytes(), name
        with z.open("point_mass_impact/fmus/PointMassImpact.fmu") as f, zipfile.ZipFile(f) as fmu:
            folders = {n.split("/")[1] for n in fmu.namelist() if n.startswith("binaries/")}
        assert folders == {"linux64", "win64", "darwin64"}
        # Nothing of the checkout beyond the package.
        assert all(n.startswith(("point_mass_impact/", "point_mass_impact-")) for n in z.namelist())
        # The benchmarks live in benches/, outside the installed package.
        assert not [n for n in z.namelist() if "bench" in n.rsplit("/", 1)[-1]]


def test_the_wheel_runs_a_study_and_run_impacts_outside_the_checkout(wheel, tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    # The venv's pins as constraints (extras are not allowed there), so the install is the
    # tested set; pip's cache makes it quick after .ci/setup.sh.
    pins = [line.split("#")[0].strip() for line in (ROOT / "fmpy_tests" / "requirements.txt").read_text().splitlines()]
    constraints = tmp_path / "constraints.txt"
    constraints.write_text("\n".join(p.replace("[distributed]", "") for p in pins if p) + "\n")
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "--quiet", "--disable-pip-version-check", "-c",
                          str(constraints), str(wheel)], capture_output=True, text=True)
    assert pip.returncode == 0, pip.stderr[-3000:]
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    # No cargo, no checkout: only the venv and the system's tools on PATH.
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "PYTHON", "CARGO", "RUSTUP"))}
    env["PATH"] = f"{venv / 'bin'}:/usr/bin:/bin"
    study = subprocess.run([str(venv / "bin" / "point-mass-impact-studies"), "design-chart", "--quiet", "--workers", "2"],
                           cwd=elsewhere, env=env, capture_output=True, text=True, timeout=600)
    assert study.returncode == 0, study.stderr[-3000:]
    written = sorted(p.relative_to(elsewhere).as_posix() for p in (elsewhere / "target" / "study").rglob("*.*"))
    assert "target/study/design-chart/design_chart.png" in written, written
    assert any(p.endswith(".csv") for p in written), written
    code = (
        "import pathlib, point_mass_impact as p, pandas as pd\n"
        "from point_mass_impact.fmu import default_fmu\n"
        "print(pathlib.Path(p.__file__).resolve().parent)\n"
        "print(default_fmu().resolve())\n"
        "r = p.run_impacts(pd.DataFrame({'tangential_damping': ['given', 'target_R_et'], 'R_et_target': 0.05,"
        " 'v_i': 10.0, 'alpha_1_deg': 30.0}), workers=2, progress=False)\n"
        "print(repr(float(r['R_et_last'][0])), repr(float(r['R_et_last'][1])))\n"
    )
    out = subprocess.run([str(venv / "bin" / "python"), "-c", code], cwd=elsewhere, env=env, capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    package, fmu, rets = out.stdout.splitlines()
    assert pathlib.Path(package).is_relative_to(venv), package
    assert pathlib.Path(fmu) == pathlib.Path(package) / "fmus" / "PointMassImpact.fmu"
    r_given, r_target = map(float, rets.split())
    # The paper's Fig. 6 impact (R_et = 0.066314, README) and the target rule's 0.05.
    assert r_given == pytest.approx(0.066314, abs=1e-6)
    assert r_target == pytest.approx(0.05, rel=1e-9)


def test_a_missing_platform_names_the_ones_the_fmu_has(tmp_path):
    """An FMU without this machine's binary: fmpy's message, and the platforms it has."""
    from point_mass_impact.fmu import MissingPlatformError, Runner

    src = ROOT / "target" / "fmu" / "PointMassImpact.fmu"
    stripped = tmp_path / "PointMassImpact.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(stripped, "w") as zout:
        for item in zin.infolist():
            if not item.filename.startswith("binaries/linux64/"):
                zout.writestr(item, zin.read(item.filename))
    with pytest.raises(MissingPlatformError) as err:
        Runner(stripped)
    text = str(err.value)
    assert "linux64" in text and "has binaries for: darwin64, win64" in text, text
    # The command line says so in one line, no traceback, no result files.
    out = subprocess.run([sys.executable, "-m", "point_mass_impact.studies", "figures", "--fmu", str(stripped),
                          "--out", str(tmp_path / "out"), "--quiet"], capture_output=True, text=True, timeout=300)
    assert out.returncode != 0 and "Traceback" not in out.stderr, out.stderr
    assert "has binaries for: darwin64, win64" in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert not any((tmp_path / "out").rglob("*.*"))
