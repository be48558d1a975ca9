"""The real PointMassImpact.fmu driven through fmpy (and checked by fmu-manipulation-toolbox).

Tolerances: the exact integrator locates every event to machine precision, so results
that do not depend on the communication step agree to 1e-9 relative (the accumulated
rounding of up to 10^4 steps); R_et against eq. (19) to 1e-9.
"""

import math
import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from pmi import Slave, restitution_from_zeta, sticking_ratio



def paper_start(zn, zt, kt_kn):
    return {"R_en": restitution_from_zeta(zn), "zeta_t": zt, "k_t": 1e6 * kt_kn}


def test_validate_fmu_finds_no_problems(fmu):
    assert validate_fmu(fmu) == []


def test_fmutool_check_passes(fmu):
    fmutool = pathlib.Path(sys.executable).with_name("fmutool")
    out = subprocess.run([str(fmutool), "-input", fmu, "-check"], capture_output=True, text=True)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert "seems to be compliant with FMI-2.0" in text, text
    assert "No semantic error" in text, text
    assert "ERROR" not in text, text


def test_only_fmi2_symbols_are_exported(fmu, tmp_path):
    import zipfile

    with zipfile.ZipFile(fmu) as z:
        z.extract("binaries/linux64/PointMassImpact.so", tmp_path)
    so = tmp_path / "binaries" / "linux64" / "PointMassImpact.so"
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True)
    symbols = sorted(line.split()[-1] for line in out.stdout.splitlines() if line.strip())
    common = ["GetTypesPlatform", "GetVersion", "SetDebugLogging", "Instantiate", "FreeInstance", "SetupExperiment",
              "EnterInitializationMode", "ExitInitializationMode", "Terminate", "Reset", "GetReal", "GetInteger", "GetBoolean",
              "GetString", "SetReal", "SetInteger", "SetBoolean", "SetString", "GetFMUstate", "SetFMUstate", "FreeFMUstate",
              "SerializedFMUstateSize", "SerializeFMUstate", "DeSerializeFMUstate", "GetDirectionalDerivative"]
    cosim = ["SetRealInputDerivatives", "GetRealOutputDerivatives", "DoStep", "CancelStep", "GetStatus", "GetRealStatus",
             "GetIntegerStatus", "GetBooleanStatus", "GetStringStatus"]
    assert symbols == sorted("fmi2" + n for n in common + cosim)


def test_the_shipped_library_loads_on_glibc_2_17(fmu, tmp_path):
    """Built against the manylinux2014 floor (cargo-zigbuild): no symbol version above
    GLIBC_2.17, so the FMU loads on RHEL/CentOS 7 and 8 and Ubuntu 20.04."""
    import re
    import zipfile

    with zipfile.ZipFile(fmu) as z:
        z.extract("binaries/linux64/PointMassImpact.so", tmp_path)
    so = tmp_path / "binaries" / "linux64" / "PointMassImpact.so"
    out = subprocess.run(["objdump", "-T", str(so)], capture_output=True, text=True, check=True).stdout
    versions = sorted({tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", out)})
    assert versions, out
    assert versions[-1] <= (2, 17), f"needs GLIBC_{'.'.join(map(str, versions[-1]))}: packaged without cargo-zigbuild? (.ci/setup.sh)"


def test_model_description_interface(fmu):
    md = read_model_description(fmu)
    assert md.fmiVersion == "2.0"
    assert md.coSimulation.modelIdentifier == "PointMassImpact"
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    names = {v.name for v in md.modelVariables}
    for n in ["m", "k_n", "k_t", "R_en", "zeta_t", "tangential_damping", "x1", "x3", "v1", "v3", "F1_ext", "F3_ext", "contact", "sliding",
              "R_et_last", "zeta_n", "region"]:
        assert n in names
    assert float(md.defaultExperiment.stopTime) > 0.005


@pytest.mark.parametrize("step", [1e-6, 1e-4, 1e-2, 1.0])
@pytest.mark.parametrize("zn,zt,kt_kn", [(0.70, 0.15, 1.0), (0.75, 0.15, 1.0), (0.36, 0.36, 0.1)])
def test_paper_cases(fmu, zn, zt, kt_kn, step):
    """MODEL.md section 7 with communication steps from 1e-6 s to 1 s."""
    stop = max(0.01, step)
    r = simulate_fmu(fmu, fmi_type="CoSimulation", start_values=paper_start(zn, zt, kt_kn), stop_time=stop, step_size=step,
                     output_interval=max(step, 1e-3), output=["R_en_last", "R_et_last", "w", "n_impacts", "v1", "v3"])
    last = r[-1]
    assert last["n_impacts"] == 1
    assert last["R_en_last"] == pytest.approx(restitution_from_zeta(zn), rel=1e-10)
    assert last["R_et_last"] == pytest.approx(sticking_ratio(kt_kn, zn, zt), rel=1e-9)
    assert last["w"] == pytest.approx(math.sqrt(kt_kn) * math.sqrt((1 - zt * zt) / (1 - zn * zn)), rel=1e-12)


def test_dem_default_rebounds_backward(fmu):
    r = simulate_fmu(fmu, fmi_type="CoSimulation", start_values={"tangential_damping": 2}, stop_time=0.01, output=["R_et_last", "R_en_last", "alpha_2_last"])
    assert r[-1]["R_et_last"] == pytest.approx(-r[-1]["R_en_last"], rel=1e-9)
    assert r[-1]["alpha_2_last"] < 0


@pytest.mark.parametrize("step", [1e-6, 1e-5, 1e-4, 1e-3, 3.3e-3, 1e-2])
def test_same_result_whatever_the_step(fmu, step):
    ref = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=0.01, step_size=1e-2, output=["x1", "x3", "v1", "v3", "R_et_last"])
    r = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=0.01, step_size=step, output_interval=max(step, 1e-4), output=["x1", "x3", "v1", "v3", "R_et_last"])
    for name in ["x1", "x3", "v1", "v3", "R_et_last"]:
        assert r[-1][name] == pytest.approx(ref[-1][name], rel=1e-9, abs=1e-15), name


def test_one_second_steps_with_gravity_and_bounces(fmu):
    start = {"g": 9.81, "theta": 0.2, "phi": 0.6, "R_en": 0.6, "x3": 0.5, "v1": 1.0, "v3": 0.0}
    out = ["x1", "x3", "v1", "v3", "n_impacts", "contact"]
    big = simulate_fmu(fmu, fmi_type="CoSimulation", start_values=start, stop_time=3.0, step_size=1.0, output=out)
    small = simulate_fmu(fmu, fmi_type="CoSimulation", start_values=start, stop_time=3.0, step_size=1e-3, output_interval=0.1, output=out)
    assert big[-1]["n_impacts"] == small[-1]["n_impacts"] > 3
    for name in ["x1", "x3", "v1", "v3"]:
        assert big[-1][name] == pytest.approx(small[-1][name], rel=1e-8, abs=1e-12), name


def test_reference_result_matches_a_fresh_run(fmu, tmp_path):
    import zipfile

    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        assert "binaries/linux64/PointMassImpact.so" in names and "documentation/index.html" in names
        # Stored, not deflated: masters unzip the FMU at every instantiation.
        assert z.getinfo("binaries/linux64/PointMassImpact.so").compress_type == zipfile.ZIP_STORED
        assert z.getinfo("modelDescription.xml").compress_type == zipfile.ZIP_DEFLATED
        csv = z.read("documentation/reference_result.csv").decode()
    header = csv.splitlines()[0].split(",")
    rows = np.array([[float(x) for x in line.split(",")] for line in csv.splitlines()[1:]])
    r = simulate_fmu(fmu, fmi_type="CoSimulation", output=header[1:])
    assert len(r) == len(rows)
    for i, name in enumerate(header):
        np.testing.assert_allclose(r[name].astype(float), rows[:, i], rtol=1e-12, atol=1e-12, err_msg=name)


def test_low_level_error_statuses_and_messages(fmu):
    s = Slave("lowlevel")
    try:
        with pytest.raises(FMICallException) as e:
            s.fmu.doStep(0.0, 1e-3)
        assert e.value.status == 3
        assert s.messages[-1][2] == "fmi2DoStep: not allowed in state instantiated"
        assert s.messages[-1][1] == "logStatusError"
        s.fmu.reset()
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.fmu.setReal([s.vr["R_en"]], [1.5])
        # A unit may follow the range ("allowed [0, 1.5708] rad").
        assert re.fullmatch(r"fmi2SetReal: variable R_en = 1\.5 is out of range: allowed \(0, 1\]( \S+)?", s.messages[-1][2]), s.messages[-1][2]
        s.fmu.reset()
        s.fmu.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.fmu.setReal([s.vr["m"]], [float("nan")])
        assert s.messages[-1][2] == "fmi2SetReal: variable m = NaN is not finite: allowed (0, inf) kg"
        s.fmu.reset()
        s.fmu.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.fmu.getReal([12345])
        assert "unknown value reference 12345" in s.messages[-1][2]
        s.fmu.reset()
        s.fmu.enterInitializationMode()
        s.fmu.exitInitializationMode()
        with pytest.raises(FMICallException):
            s.fmu.doStep(1.0, 1e-3)
        assert "does not match the instance's time" in s.messages[-1][2]
    finally:
        s.close()


def test_events_are_logged(fmu):
    s = Slave("events")
    try:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        s.fmu.setReal([s.vr["x3"], s.vr["phi"]], [0.001, math.radians(20)])
        s.fmu.exitInitializationMode()
        t = 0.0
        for _ in range(100):
            s.fmu.doStep(t, 1e-4)
            t += 1e-4
        events = [m for (_, cat, m) in s.messages if cat == "logEvents"]
        assert any("touch-down" in m for m in events), events
        assert any("stick to slip" in m for m in events), events
        assert any("separation" in m for m in events), events
    finally:
        s.close()


def test_fmu_state_get_set_serialize(fmu):
    s = Slave("state")
    try:
        f = s.fmu
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.exitInitializationMode()
        f.doStep(0.0, 1e-3)
        state = f.getFMUstate()
        before = s.real("v1", "v3")
        f.doStep(1e-3, 4e-3)
        after = s.real("v1", "v3")
        f.setFMUstate(state)
        assert s.real("v1", "v3") == before
        f.doStep(1e-3, 4e-3)
        assert s.real("v1", "v3") == after
        blob = f.serializeFMUstate(state)
        restored = f.deSerializeFMUstate(blob)
        f.setFMUstate(restored)
        assert s.real("v1", "v3") == before
        corrupted = bytearray(blob)
        corrupted[50] ^= 0xFF
        with pytest.raises(FMICallException):
            f.deSerializeFMUstate(bytes(corrupted))
        assert "checksum" in s.messages[-1][2]
        f.setFMUstate(restored)
        f.doStep(1e-3, 4e-3)
        assert s.real("v1", "v3") == after
        f.freeFMUstate(state)
        f.freeFMUstate(restored)
    finally:
        s.close()
