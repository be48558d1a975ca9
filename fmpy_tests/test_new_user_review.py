"""The new-user review's findings in the study package, the bench drivers and the
documents: each bad input exits 2 with one line (option, value as typed, allowed range),
or raises a ValueError naming the argument; the documents agree with the model.

FMU messages may carry a unit after the range ("allowed [0, 1.5708] rad"): the checks
below look for the range's text, never for the end of the line after it."""

import os
import pathlib
import re
import shutil
import subprocess
import sys

import pandas as pd
import pytest

from point_mass_impact import run_impacts
from point_mass_impact.peers import yade
from point_mass_impact.studies.__main__ import main, parser
from point_mass_impact.validate import STIFFNESS_RATIO_RANGE

from pmi import FMU

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMU3 = ROOT / "target" / "fmu" / "PointMassImpact-fmi3.fmu"
CASE = {"v_i": 1.0, "alpha_1_deg": 30.0}


def run_cli(argv, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    return exit_.value.code, capsys.readouterr()


def one_line(code, captured, *words):
    assert code == 2, captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert "Traceback" not in captured.err
    return lines[0]


REFUSED = [
    # 2: a step that would make ~9e10 angles
    (["incidence", "--step-deg", "1e-9"], ["incidence: --step-deg 1e-9 deg is out of range", "[0.01, 89] deg"]),
    # 4: the value as typed, never rounded into the range
    (["monte-carlo", "--cases", "100000001"], ["--cases 100000001 is out of range", "[1, 100000000]"]),
    (["monte-carlo", "--cases", "1e9"], ["--cases 1e9 is out of range", "[1, 100000000]"]),
    (["rockfall", "--stop-time", "1e7"], ["--stop-time 1e7 s is out of range", "(0, 1000000] s"]),
    (["incidence", "--R-en", "1e-400"], ["--R-en 1e-400 is out of range", "(0, 1]"]),
    # 7: one range for k_t/k_n, the FMU's
    (["incidence", "--k-ratio", "0"], ["--k-ratio 0 is out of range", "[1e-9, 1e9]"]),
    (["incidence", "--k-ratio", "1e10"], ["--k-ratio 1e10 is out of range", "[1e-9, 1e9]"]),
    # 3: an empty --fmu is not the current folder
    (["incidence", "--fmu", ""], ["incidence: --fmu '' is empty"]),
    (["incidence", "--fmu", "/nonexistent.fmu"], ["incidence: --fmu /nonexistent.fmu: no such file"]),
    # nits: a normal law mostly outside the range; NaN in a law
    (["monte-carlo", "--R-en-dist", "normal:5:0.1"], ["--R-en-dist normal:5:0.1", "less than 1e-300", "(0, 1]", "at least 0.001"]),
    (["monte-carlo", "--zeta-t-dist", "nan"], ["--zeta-t-dist nan", "finite", "[0, 1)"]),
    (["monte-carlo", "--R-en-dist", "uniform:1e-400:0.5"], ["--R-en-dist uniform:1e-400:0.5: LO = 1e-400 outside", "(0, 1]"]),
    (["monte-carlo", "--R-en-dist", "1e-400"], ["--R-en-dist 1e-400: 1e-400 is out of range", "(0, 1]"]),
    # nit: all names itself
    (["all", "--R-en", "0.5"], ["all: --R-en", "not used by every study"]),
]


@pytest.mark.parametrize("argv,words", REFUSED, ids=[" ".join(a) for a, _ in REFUSED])
def test_refused_with_one_line_and_nothing_written(argv, words, fmu, tmp_path, capsys):
    out = tmp_path / "out"
    extra = [] if "--fmu" in argv else ["--fmu", fmu]
    code, captured = run_cli(argv + ["--out", str(out)] + extra, capsys)
    one_line(code, captured, *words)
    assert captured.out == "" and not out.exists()


def test_help_states_the_ranges_and_the_default_fmu():
    text = " ".join(parser().format_help().split())
    lo, hi = STIFFNESS_RATIO_RANGE
    assert (lo, hi) == (1e-9, 1e9)
    assert "k_t/k_n in [1e-9, 1e9]" in text
    assert "alpha_1 step in deg, [0.01, 89]" in text
    assert "else the one inside the package" in text and "else target/fmu/PointMassImpact.fmu" not in text


def test_the_api_names_its_arguments(fmu):
    with pytest.raises(ValueError, match=r"^fmu= '' is empty"):
        run_impacts([CASE], fmu="", workers=1)
    with pytest.raises(FileNotFoundError, match=r"^fmu= /nonexistent.fmu: no such file"):
        run_impacts([CASE], fmu="/nonexistent.fmu", workers=1)
    with pytest.raises(ValueError, match=r"^scheduler= '': give None \(processes\), 'local' or a scheduler address"):
        run_impacts([CASE] * 3, fmu=fmu, scheduler="")


def test_case_columns_say_what_they_may_be(fmu):
    with pytest.raises(ValueError, match="unknown case columns") as exc:
        run_impacts([dict(CASE, nope=1.0)], fmu=fmu, workers=1)
    assert "early_return_at_stick_slip" not in str(exc.value) and "'R_en'" in str(exc.value)
    r = run_impacts([dict(CASE, tangential_damping=2.5), dict(CASE, tangential_damping=7.0)], fmu=fmu, workers=1)
    assert r.error[0].startswith("tangential_damping = 2.5 is not an integer (allowed one of given (1)"), r.error[0]
    assert r.error[1].startswith("tangential_damping = 7 is out of range: allowed one of given (1)"), r.error[1]


def test_the_yade_table_header_escapes_its_pipes():
    row = yade.header(["case", "|Yade - exact| R_et"]).splitlines()[0]
    assert row == r"| case | \|Yade - exact\| R_et |"
    table = yade.markdown(pd.DataFrame({"case": ["a"], "|Yade - exact| R_et": [0.5]}))
    # Every row has as many unescaped separators as the header.
    counts = {len(re.findall(r"(?<!\\)\|", line)) for line in table.splitlines()}
    assert counts == {3}, table
    committed = (ROOT / "VALIDATION.md").read_text()
    assert r"| \|Yade - exact\| R_et |" in committed and " |Yade - exact| R_et |" not in committed


def bench(*args):
    return subprocess.run([sys.executable, str(ROOT / "benches" / "simulate_fmu.py"), *args], capture_output=True, text=True,
                          timeout=300)


@pytest.mark.parametrize("args,words", [
    (["--anchor", str(FMU), "--runs", "0"], ["--runs 0: allowed whole numbers >= 1"]),
    (["--anchor", str(FMU), "--runs", "-1"], ["--runs -1: allowed whole numbers >= 1"]),
    (["--anchor", "/nope.fmu"], ["--anchor /nope.fmu: no such file"]),
    (["--anchor", str(FMU3)], ["is an FMI 3.0 FMU: the anchor is the FMI 2.0 BouncingBall"]),
    (["--anchor", str(FMU), "--fmu", ""], ["--fmu '' is empty"]),
], ids=["runs 0", "runs -1", "missing anchor", "fmi3 anchor", "empty fmu"])
def test_simulate_fmu_bench_refuses_bad_options(args, words):
    done = bench(*args)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert done.stdout == ""


def outputs_and_variables():
    text = (ROOT / "modelDescription" / "modelDescription.xml").read_text()
    return text.count('causality="output"'), text.count("<ScalarVariable")


def test_the_documents_count_the_model_description():
    outputs, variables = outputs_and_variables()
    readme, benchmarks = (ROOT / "README.md").read_text(), (ROOT / "BENCHMARKS.md").read_text()
    assert f"all {outputs} outputs" in readme
    assert f"every output ({outputs})" in benchmarks and f"{variables} variables" in benchmarks
    for stale in ("all 21 outputs", "(21)", "48 variables", "2.9 times"):
        assert stale not in readme and stale not in benchmarks, stale


def test_the_documents_name_no_shipped_terrain_files():
    terrain = (ROOT / "docs" / "TERRAIN.md").read_text()
    assert "shipped" not in terrain


def c_abi(*args):
    """benches/c_abi.rs through cargo (built once in the bench profile, then reused)."""
    if shutil.which("cargo") is None:
        pytest.skip("cargo is not on PATH")
    return subprocess.run(["cargo", "bench", "--locked", "--quiet", "--bench", "c_abi", "--", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=1200)


def test_c_abi_refuses_an_empty_selection():
    done = c_abi("--only", "free_flight")
    assert done.returncode == 2 and done.stdout == "", (done.stdout, done.stderr)
    line = [ln for ln in done.stderr.splitlines() if ln.startswith("c_abi:")]
    assert line == [line[0]] and "--only free_flight matches no scenario" in line[0] and "free flight (x3 = 100 m, falling)" in line[0]


@pytest.mark.skipif(not os.environ.get("PMI_ANCHOR"), reason="PMI_ANCHOR (a BouncingBall.fmu, FMI 2.0, built locally) not set")
def test_c_abi_prints_the_header_first():
    # The anchor must be another model: the driver unpacks each FMU by its model name, so
    # ours as the anchor would overwrite the library it has loaded.
    done = c_abi("--anchor", os.environ["PMI_ANCHOR"], "--runs", "1", "--steps", "10", "--only", "free flight", "--integrator", "exact")
    assert done.returncode == 0, done.stderr
    table = [line for line in done.stdout.splitlines() if line.startswith("|")]
    assert table[0].startswith("| scenario (exact) | H = 1e-3 s | H = 1e-4 s |"), done.stdout
    assert table[1] == "|---|---:|---:|"
    assert table[2].startswith("| Reference FMUs BouncingBall (anchor) |") and table[3].startswith("| free flight")
    assert len(table) == 4, done.stdout
