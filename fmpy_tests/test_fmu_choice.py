"""Which FMU the study package drives, and what a wrong choice says: the FMI 3.0 FMU, a
missing file that was named, a relative path to an FMU whose binary does not load (fmpy
leaves the working folder inside its extraction then), each one line, exit 2."""

import os
import subprocess
import sys
import zipfile

import pytest

from pmi import ROOT

FMU3 = ROOT / "target" / "fmu" / "PointMassImpact-fmi3.fmu"


def study(args, cwd):
    return subprocess.run([sys.executable, "-m", "point_mass_impact.studies", *args], capture_output=True, text=True,
                          timeout=300, cwd=cwd)


def test_the_fmi3_fmu_is_refused_with_the_reason(tmp_path):
    out = study(["design-chart", "--fmu", str(FMU3), "--out", str(tmp_path / "out")], tmp_path)
    assert out.returncode == 2, out.stderr
    assert "is an FMI 3.0 FMU: the studies drive the FMI 2.0 one" in out.stderr, out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr
    assert not (tmp_path / "out").exists()


def test_a_named_missing_fmu_gets_no_checkout_advice(tmp_path):
    out = study(["design-chart", "--fmu", "/nonexistent/x.fmu", "--out", str(tmp_path / "out")], tmp_path)
    assert out.returncode == 2
    assert out.stderr.strip().endswith("--fmu /nonexistent/x.fmu: no such file"), out.stderr
    env = dict(os.environ, PMI_FMU="/nope.fmu")
    out = subprocess.run([sys.executable, "-m", "point_mass_impact.studies", "table1", "--out", str(tmp_path / "o")],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path, env=env)
    assert out.returncode == 2 and out.stderr.strip().endswith("PMI_FMU /nope.fmu: no such file"), out.stderr


def test_a_relative_path_to_an_unloadable_binary_is_still_found(tmp_path):
    """A binary that does not load (here: not a library at all): the message comes from
    fmpy's failed load, not from the FMU file no longer being found."""
    from point_mass_impact.fmu import Runner

    src = ROOT / "target" / "fmu" / "PointMassImpact.fmu"
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(broken, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "binaries/linux64/PointMassImpact.so":
                data = b"not a shared library"
            zout.writestr(item, data)
    here = os.getcwd()
    os.chdir(tmp_path)
    try:
        with pytest.raises(Exception) as err:
            Runner("broken.fmu")
        assert os.getcwd() == str(tmp_path), "the working folder is restored"
        assert "No such file" not in str(err.value) or "PointMassImpact.so" in str(err.value), err.value
    finally:
        os.chdir(here)
