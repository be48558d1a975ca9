"""The FMI 3.0 FMU through fmpy: validation, simulate_fmu equal to the FMI 2.0 FMU value for
value, and early return with event mode through FMU3Slave."""

import math
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from pmi import FMU, ROOT, Slave

FMU3 = FMU.with_name("PointMassImpact-fmi3.fmu")

BOUNCING = {"g": 9.81, "R_en": 0.5, "m": 10.0, "x3": 1.0, "v1": 0.3, "v3": 0.0}
# The paper's cases: the Fig. 6 default, sliding, the DEM default rule, k_t/k_n = 0.1.
PAPER_CASES = [
    {},
    {"phi": 0.6},
    {"tangential_damping": 2},
    {"k_t": 1e5, "zeta_t": 0.3},
    {"separation": 2, "R_en": 0.5},
]


@pytest.fixture(scope="module")
def fmu3():
    if not FMU3.exists():
        pytest.fail(f"{FMU3} is missing: .ci/setup.sh builds it")
    return str(FMU3)


def test_validate_fmu_finds_no_problems(fmu3):
    assert validate_fmu(fmu3) == []


def test_fmutool_check_passes(fmu3):
    """fmu-manipulation-toolbox checks the XML against the FMI 3.0 schema."""
    import pathlib
    import sys
    fmutool = pathlib.Path(sys.executable).with_name("fmutool")
    out = subprocess.run([str(fmutool), "-input", fmu3, "-check"], capture_output=True, text=True)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert "seems to be compliant with FMI-3.0" in text, text
    assert "No semantic error" in text, text
    assert "ERROR" not in text, text


def test_layout_and_exports(fmu3, tmp_path):
    with zipfile.ZipFile(fmu3) as z:
        names = set(z.namelist())
        assert {"modelDescription.xml", "binaries/x86_64-linux/PointMassImpact.so",
                "documentation/index.html", "documentation/reference_result.csv"} <= names
        assert not any(n.startswith("binaries/linux64") for n in names)
        assert z.getinfo("binaries/x86_64-linux/PointMassImpact.so").compress_type == zipfile.ZIP_STORED
        z.extract("binaries/x86_64-linux/PointMassImpact.so", tmp_path)
        committed = (ROOT / "modelDescription" / "fmi3" / "modelDescription.xml").read_bytes()
        assert z.read("modelDescription.xml") == committed
    out = subprocess.run(["nm", "-D", "--defined-only", str(tmp_path / "binaries/x86_64-linux/PointMassImpact.so")],
                         capture_output=True, text=True, check=True).stdout
    exported = {line.split()[-1] for line in out.splitlines() if line.strip()}
    assert all(n.startswith("fmi3") for n in exported), sorted(n for n in exported if not n.startswith("fmi3"))
    # Every function of the FMI 3.0 API is there (the Reference FMUs' header lists 75).
    assert len(exported) == 75
    # And the FMI 2.0 FMU exports only FMI 2.0's.
    with zipfile.ZipFile(str(FMU)) as z:
        z.extract("binaries/linux64/PointMassImpact.so", tmp_path)
    out = subprocess.run(["nm", "-D", "--defined-only", str(tmp_path / "binaries/linux64/PointMassImpact.so")],
                         capture_output=True, text=True, check=True).stdout
    exported2 = {line.split()[-1] for line in out.splitlines() if line.strip()}
    assert all(n.startswith("fmi2") for n in exported2)
    # Both read the same table: same names, value references and start values.
    md2 = read_model_description(str(FMU))
    md3 = read_model_description(fmu3)
    assert md3.instantiationToken == md2.guid
    v2 = [(v.name, v.valueReference, v.causality, v.start) for v in md2.modelVariables]
    v3 = [(v.name, v.valueReference, v.causality, v.start) for v in md3.modelVariables]
    assert v2 == v3
    assert md3.coSimulation.hasEventMode and md3.coSimulation.mightReturnEarlyFromDoStep
    assert md3.coSimulation.providesIntermediateUpdate


def test_the_fmi3_library_loads_on_glibc_2_17(fmu3, tmp_path):
    with zipfile.ZipFile(fmu3) as z:
        z.extract("binaries/x86_64-linux/PointMassImpact.so", tmp_path)
    so = tmp_path / "binaries" / "x86_64-linux" / "PointMassImpact.so"
    out = subprocess.run(["objdump", "-T", str(so)], capture_output=True, text=True, check=True).stdout
    versions = sorted({tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", out)})
    assert versions and versions[-1] <= (2, 17), f"needs GLIBC_{versions[-1]}: packaged without cargo-zigbuild? (.ci/setup.sh)"


def _outputs(fmu):
    md = read_model_description(fmu)
    return [v.name for v in md.modelVariables if v.causality == "output" and v.type != "String"]


@pytest.mark.parametrize("case", PAPER_CASES + [BOUNCING])
@pytest.mark.parametrize("step", [1e-6, 1e-4, 1e-3, 0.1, 1.0])
def test_simulate_fmu_equals_fmi2_value_for_value(fmu3, case, step):
    stop = 3.0 if case is BOUNCING else (0.01 if step < 0.1 else 2.0)
    if step == 1e-6 and case is BOUNCING:
        stop = 0.5
    output = _outputs(fmu3)
    kw = dict(start_values=case, stop_time=stop, output_interval=step, output=output)
    r2 = simulate_fmu(str(FMU), **kw)
    r3 = simulate_fmu(fmu3, **kw)
    assert len(r2) == len(r3)
    for name in ["time"] + output:
        assert np.array_equal(r2[name], r3[name]), name


def _slave(fmu3, event_mode, early_return, messages, intermediate_update=None):
    md = read_model_description(fmu3)
    d = extract(fmu3)
    vr = {v.name: v.valueReference for v in md.modelVariables}

    def log(env, status, category, message):
        messages.append((status, category.decode(), message.decode()))

    s = FMU3Slave(guid=md.instantiationToken, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="fmi3test")
    s.instantiate(loggingOn=False, eventModeUsed=event_mode, earlyReturnAllowed=early_return, logMessage=log,
                  intermediateUpdate=intermediate_update)
    return s, vr, d


def _core_event_times_from_fmi2(stop):
    """Touch-down and separation times of the bouncing ball as the FMI 2.0 FMU finds them
    inside one step (its logEvents messages, 9 decimals)."""
    s = Slave(name="fmi2events")
    s.fmu.setDebugLogging(True, ["logEvents"])
    s.fmu.setReal([s.vr[k] for k in BOUNCING], list(BOUNCING.values()))
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.fmu.exitInitializationMode()
    s.fmu.doStep(0.0, stop)
    times = []
    for _, _, m in s.messages:
        hit = re.match(r"t = ([0-9.]+) s: (touch-down|separation)", m)
        if hit:
            times.append((hit.group(2) == "touch-down", float(hit.group(1))))
    s.fmu.terminate()
    s.close()
    return times


def test_early_return_with_event_mode(fmu3):
    messages = []
    s, vr, d = _slave(fmu3, True, True, messages)
    try:
        s.setFloat64([vr[k] for k in BOUNCING], list(BOUNCING.values()))
        s.enterInitializationMode(startTime=0.0)
        s.exitInitializationMode()
        # Event mode after initialization: nothing to report yet.
        assert s.updateDiscreteStates()[3] is False
        s.enterStepMode()
        # One long doStep across the first impact returns at the touch-down.
        event, terminate, early, t = s.doStep(0.0, 10.0)
        assert early and event and not terminate
        assert t == pytest.approx(math.sqrt(2 * 1.0 / 9.81), rel=1e-12)
        assert s.getBoolean([vr["contact"]]) == [True]
        s.enterEventMode()
        need_update, terminate, nominals, values_changed, next_defined, _ = s.updateDiscreteStates()
        assert values_changed and not need_update and not terminate and not next_defined
        s.enterStepMode()
        # The run continues to the separation and returns there.
        event, _, early, t2 = s.doStep(t, 10.0 - t)
        assert early and event and t2 > t
        assert s.getBoolean([vr["contact"]]) == [False]
        assert s.getInt32([vr["n_impacts"]]) == [1]
        # The impact's ratios as the FMI 2.0 FMU finds them inside one step to t2.
        f2 = Slave(name="fmi2ratios", logging_on=False)
        f2.fmu.setReal([f2.vr[k] for k in BOUNCING], list(BOUNCING.values()))
        f2.fmu.setupExperiment(startTime=0.0)
        f2.fmu.enterInitializationMode()
        f2.fmu.exitInitializationMode()
        f2.fmu.doStep(0.0, t2)
        ratios = ["R_en_last", "R_et_last", "t_c_last"]
        expected_ratios = f2.real(*ratios)
        f2.close()
        for got, want in zip(s.getFloat64([vr[n] for n in ratios]), expected_ratios):
            assert got == pytest.approx(want, rel=1e-12)
        s.enterEventMode()
        assert s.updateDiscreteStates()[3]
        s.enterStepMode()
        # The rest of the bounces: early-return times equal the FMI 2.0 FMU's event times.
        expected = _core_event_times_from_fmi2(3.0)
        seen = [(True, t), (False, t2)]
        now = t2
        while True:
            event, _, early, last = s.doStep(now, 3.0 - now)
            if not early:
                break
            seen.append((s.getBoolean([vr["contact"]])[0], last))
            s.enterEventMode()
            s.updateDiscreteStates()
            s.enterStepMode()
            now = last
        assert len(seen) == len(expected) and len(seen) >= 6
        for (contact, t_seen), (touch, t_expected) in zip(seen, expected):
            assert contact == touch
            assert t_seen == pytest.approx(t_expected, abs=1e-9)  # the log's 9 decimals
        s.terminate()
    finally:
        s.freeInstance()
        shutil.rmtree(d, ignore_errors=True)


def test_simulate_fmu_with_early_return_records_the_impacts(fmu3):
    result = simulate_fmu(fmu3, start_values=BOUNCING, stop_time=1.0, output_interval=0.1,
                          early_return_allowed=True, use_event_mode=True, output=["x3", "contact", "n_impacts"])
    touchdown = math.sqrt(2 / 9.81)
    # A row at the touch-down instant, between the output points.
    assert np.any(np.isclose(result["time"], touchdown, rtol=1e-12, atol=0))
    at = result[np.isclose(result["time"], touchdown, rtol=1e-12, atol=0)]
    assert abs(at["x3"][0]) < 1e-12
    assert result["n_impacts"][-1] >= 1


def test_intermediate_update_gets_each_event_time(fmu3):
    times = []

    def update(env, t, set_requested, get_allowed, finished, can_return_early, requested, requested_time):
        times.append((t, bool(can_return_early)))
        requested[0] = False

    messages = []
    s, vr, d = _slave(fmu3, False, False, messages, intermediate_update=update)
    try:
        s.setFloat64([vr[k] for k in BOUNCING], list(BOUNCING.values()))
        s.enterInitializationMode(startTime=0.0)
        s.exitInitializationMode()
        event, _, early, last = s.doStep(0.0, 3.0)
        assert not early and not event
        expected = _core_event_times_from_fmi2(3.0)
        assert len(times) == len(expected)
        for (t, can), (_, te) in zip(times, expected):
            assert t == pytest.approx(te, abs=1e-9)
            assert can is False
    finally:
        s.freeInstance()
        shutil.rmtree(d, ignore_errors=True)


def test_bad_input_gets_a_clear_fmi3_error(fmu3):
    messages = []
    s, vr, d = _slave(fmu3, False, False, messages)
    try:
        with pytest.raises(Exception):
            s.setFloat64([vr["R_en"]], [1.5])
        # A unit may follow the range ("allowed [0, 1.5708] rad").
        assert re.fullmatch(r"fmi3SetFloat64: variable R_en = 1\.5 is out of range: allowed \(0, 1\]( \S+)?", messages[-1][2]), messages[-1][2]
        assert messages[-1][0] == 3 and messages[-1][1] == "logStatusError"
    finally:
        s.freeInstance()
        shutil.rmtree(d, ignore_errors=True)
