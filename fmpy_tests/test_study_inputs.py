"""Bad input at every entry point of the study package (issue 21): refused before anything
runs, with the option, the value and the allowed range in the unit typed; no result files,
no traceback; nothing substituted or clipped.

The command line is driven in-process (`main(argv)`, the same code as `python -m`), so
that the 30-odd refusals cost milliseconds each; one run goes through a real subprocess.
Sampling tolerances: a mean of n draws is compared with the law's to 5 standard errors
(sd / sqrt(n)); a standard deviation to 5 of its standard errors (about sd / sqrt(2 n)):
both fail by chance with a probability below 1e-6.
"""

import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from point_mass_impact import run_impacts, trajectory
from point_mass_impact.fmu import ModelInfo
from point_mass_impact.studies import run_study
from point_mass_impact.studies.__main__ import main
from point_mass_impact.studies.monte_carlo import Distribution
from point_mass_impact.validate import InputError

#: (argv after the study name's options, words the one-line message must hold). Every
#: example of the issue's "Found" list, and the neighbours a user would try next.
REFUSED = [
    (["incidence", "--R-en", "0"], ["--R-en 0", "out of range", "(0, 1]"]),
    (["incidence", "--R-en", "1.5"], ["--R-en 1.5", "(0, 1]"]),
    (["incidence", "--zeta-t", "1.2"], ["--zeta-t 1.2", "[0, 1)"]),
    (["incidence", "--phi-deg", "-1"], ["--phi-deg -1 deg", "[0, 90] deg"]),
    (["incidence", "--separation", "force", "--R-en", "0.1"], ["--R-en 0.1", "--separation force", "(0.135335, 1]"]),
    (["incidence", "--rules", "given,nope"], ["--rules", "'nope'", "given, equal_to_normal"]),
    (["incidence", "--separation", "bogus"], ["--separation bogus", "overlap, force"]),
    (["design-chart", "--R-en", "0"], ["--R-en 0", "(0, 1]"]),
    (["design-chart", "--resolution", "1"], ["--resolution 1", "[2, 2000]"]),
    (["rockfall", "--height", "-3"], ["--height -3 m", "(0, inf) m"]),
    (["rockfall", "--R-en", "0"], ["--R-en 0", "(0, 1]"]),
    (["rockfall", "--k-ratio", "0"], ["--k-ratio 0", "[1e-9, 1e9]"]),
    (["rockfall", "--slope-deg", "95"], ["--slope-deg 95 deg", "(-90, 90) deg"]),
    (["rockfall", "--stop-time", "0"], ["--stop-time 0 s", "(0, 1000000] s"]),
    (["monte-carlo", "--cases", "0"], ["--cases 0", "[1, 100000000]"]),
    (["monte-carlo", "--cases", "-5"], ["--cases -5", "[1, 100000000]"]),
    (["monte-carlo", "--cases", "abc"], ["--cases 'abc' is not a number", "[1, 100000000]"]),
    (["monte-carlo", "--workers", "0"], ["--workers 0", ">= 1"]),
    (["monte-carlo", "--k-ratio-dist", "loguniform:0:1"], ["--k-ratio-dist loguniform:0:1", "0 < LO"]),
    (["monte-carlo", "--R-en-dist", "uniform:0:0.5"], ["--R-en-dist uniform:0:0.5", "LO = 0", "(0, 1]", "never clipped"]),
    (["monte-carlo", "--zeta-t-dist", "1.5"], ["--zeta-t-dist 1.5", "[0, 1)"]),
    (["monte-carlo", "--alpha-deg-dist", "uniform:1:90"], ["--alpha-deg-dist uniform:1:90", "HI = 90", "[0, 90) deg"]),
    (["monte-carlo", "--v-i-dist", "normal:-50:1"], ["--v-i-dist normal:-50:1", "(0, inf) m/s"]),
    (["monte-carlo", "--R-en-dist", "triangle:1:2"], ["unknown kind 'triangle'"]),
    (["monte-carlo", "--table", "xlsx"], ["--table xlsx", "auto, csv, npz, none"]),
    (["table1", "--k-ratio", "0.5", "--phi-deg", "20"], ["--k-ratio, --phi-deg do not apply to table1", "--separation, --resolution"]),
    (["figures", "--R-en", "0.5"], ["--R-en does not apply to figures", "its options: --separation"]),
    (["design-chart", "--cases", "10"], ["--cases does not apply to design-chart", "--R-en"]),
    (["all", "--R-en", "0.3"], ["--R-en", "not used by every study"]),
    (["table1", "--scheduler", "nowhere"], ["--scheduler nowhere", "tcp://host:8786"]),
    (["monte-carlo", "--cas", "5"], ["unrecognized arguments: --cas 5"]),  # no abbreviations
]


def run_cli(argv, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    return exit_.value.code, capsys.readouterr()


@pytest.mark.parametrize("argv,words", REFUSED, ids=[" ".join(a) for a, _ in REFUSED])
def test_each_bad_option_exits_2_with_one_line_and_writes_nothing(argv, words, fmu, tmp_path, capsys):
    out = tmp_path / "out"
    code, captured = run_cli(argv + ["--out", str(out), "--fmu", fmu], capsys)
    assert code == 2
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert "Traceback" not in captured.err and captured.out == ""
    assert not out.exists()


def test_out_naming_a_file_is_refused(fmu, tmp_path, capsys):
    target = tmp_path / "a_file.csv"
    target.write_text("keep me\n")
    code, captured = run_cli(["table1", "--out", str(target), "--fmu", fmu], capsys)
    assert code == 2 and "--out" in captured.err and "names a file" in captured.err and "Traceback" not in captured.err
    assert target.read_text() == "keep me\n"
    code, captured = run_cli(["table1", "--out", str(target / "below"), "--fmu", fmu], capsys)
    assert code == 2 and "is a file" in captured.err


def test_a_missing_fmu_is_an_input_error(tmp_path, capsys):
    code, captured = run_cli(["table1", "--fmu", str(tmp_path / "none.fmu"), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "--fmu " in captured.err and "none.fmu: no such file" in captured.err and "Traceback" not in captured.err


def test_a_bug_shows_its_traceback_and_says_it_is_one(fmu, tmp_path, capsys, monkeypatch):
    from point_mass_impact.studies import table1

    def broken(ctx):
        raise ZeroDivisionError("a deliberate bug")

    monkeypatch.setattr(table1, "run", broken)
    code, captured = run_cli(["table1", "--fmu", fmu, "--out", str(tmp_path / "o"), "--quiet"], capsys)
    assert code == 1 and "Traceback" in captured.err and "ZeroDivisionError" in captured.err
    assert "this is a bug in point_mass_impact" in captured.err


def test_the_command_through_a_subprocess(fmu, tmp_path):
    bad = subprocess.run([sys.executable, "-m", "point_mass_impact.studies", "rockfall", "--height", "-3", "--out", str(tmp_path / "r"),
                          "--fmu", fmu], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.strip() == "rockfall: --height -3 m is out of range: allowed (0, inf) m"
    assert not (tmp_path / "r").exists()


def test_the_python_api_refuses_the_same_way(fmu, tmp_path):
    with pytest.raises(InputError, match=r"R_en 0 is out of range: allowed \(0, 1\]"):
        run_study("incidence", out=tmp_path / "i", fmu=fmu, R_en=0)
    with pytest.raises(InputError, match="does not apply to table1"):
        run_study("table1", out=tmp_path / "t", fmu=fmu, k_ratio=0.5)
    with pytest.raises(InputError, match="workers 0"):
        run_study("table1", out=tmp_path / "t", fmu=fmu, workers=0)
    assert not (tmp_path / "i").exists() and not (tmp_path / "t").exists()


# -- run_impacts: no silent substitution -------------------------------------------------


def test_missing_values_are_error_rows_never_the_start_value(fmu):
    cases = pd.DataFrame({"R_en": [0.3, np.nan, 0.3], "zeta_t": [0.2, 0.2, np.nan], "v_i": 10.0, "alpha_1_deg": 30.0})
    r = run_impacts(cases, fmu=fmu, workers=1)
    assert r.error.isna().tolist() == [True, False, False]
    assert "R_en is missing" in r.error[1] and "zeta_t is missing" in r.error[2]
    assert r.loc[1:, ["R_en_last", "R_et_last", "alpha_2_last", "t_c_last", "zeta_t_impact"]].isna().all().all()
    assert r.n_impacts[1:].isna().all()
    # A list of dicts with different keys: the row without a key is an error row.
    rows = run_impacts([{"zeta_t": 0.3, "v_i": 10, "alpha_1_deg": 30}, {"v_i": 10, "alpha_1_deg": 30}], fmu=fmu)
    assert rows.error[0] is None or pd.isna(rows.error[0])
    assert "zeta_t is missing" in rows.error[1] and math.isnan(rows.R_et_last[1])
    # A column with no usable value is refused before anything runs, naming it.
    with pytest.raises(ValueError, match="column zeta_t has no usable value"):
        run_impacts(pd.DataFrame({"zeta_t": [np.nan, np.nan]}), fmu=fmu)
    with pytest.raises(ValueError, match="R_en = 1.5 is out of range"):
        run_impacts({"R_en": 1.5, "zeta_t": [0.1, 0.2]}, fmu=fmu)
    # An empty table is an empty result, not an error.
    assert len(run_impacts(pd.DataFrame({"R_en": [], "tangential_damping": []}), fmu=fmu)) == 0
    bad_text = run_impacts(pd.DataFrame({"zeta_t": [0.1, "high"]}), fmu=fmu)
    assert "zeta_t = 'high' is not a number" in bad_text.error[1] and bad_text.error.notna().sum() == 1


def test_impacts_that_cannot_happen_are_error_rows(fmu):
    cases = [
        {"v1": 1.0, "v3": 2.0},  # moving away from the plane
        {"v1": 0.0, "v3": 0.0},  # zero speed
        {"v1": 3.0, "v3": 0.0},  # grazing
        {"v_i": 10.0, "alpha_1_deg": 90.0},  # grazing through the incidence angle (cos(90 deg) taken as 0 exactly)
        {"x3": 0.5, "v1": 0.0, "v3": -1.0},  # above the plane, no touch-down within 1.5 t_c
        {"x3": -1e-3, "v1": 0.0, "v3": 1.0},  # inside the plane
        {"v_i": 10.0, "alpha_1_deg": 95.0},  # not an incidence angle
        {"v1": 5.0, "v3": -8.66},  # a real impact, for contrast
    ]
    full = [{"x1": 0.0, "x3": 0.0, "v1": np.nan, "v3": np.nan} for _ in cases]
    frames = []
    for case in cases:
        frames.append(run_impacts([case], fmu=fmu, workers=1))
    words = ["moving away from the plane", "zero speed", "grazing the plane", "grazing the plane", "above the plane",
             "inside the plane", "alpha_1_deg = 95 deg is out of range: allowed [0, 90] deg"]
    for r, word in zip(frames, words):
        assert word in r.error[0], r.error[0]
        assert math.isnan(r.R_en_last[0]) and math.isnan(r.R_et_last[0]) and math.isnan(r.alpha_2_last[0])
    assert pd.isna(frames[-1].error[0]) and frames[-1].n_impacts[0] == 1
    assert len(full) == len(cases)
    # Given time to fall, the block above the plane does land.
    landed = run_impacts([{"x3": 0.5, "v1": 0.0, "v3": -1.0, "duration": 1.0}], fmu=fmu)
    assert pd.isna(landed.error[0]) and landed.n_impacts[0] == 1


def test_deg_columns_equal_their_rad_columns(fmu):
    rad = run_impacts([{"phi": math.radians(25.0), "v_i": 10, "alpha_1_deg": 60}], fmu=fmu)
    deg = run_impacts([{"phi_deg": 25.0, "v_i": 10, "alpha_1_deg": 60}], fmu=fmu)
    assert rad.R_et_last[0] == deg.R_et_last[0]
    refused = run_impacts([{"phi_deg": 95.0, "v_i": 10, "alpha_1_deg": 60}], fmu=fmu)
    assert "phi_deg = 95 deg is out of range: allowed [0, 90] deg" in refused.error[0]


def test_trajectory_refuses_bad_values(fmu):
    from point_mass_impact import TrajectoryError

    with pytest.raises(TrajectoryError, match=r"R_en = 0 is out of range: allowed \(0, 1\]"):
        trajectory({"R_en": 0.0}, 0.01, 1e-3, fmu=fmu)
    with pytest.raises(ValueError, match="dt = -1"):
        trajectory({}, 0.01, -1, fmu=fmu)


def test_no_progress_bar_redraws_in_a_log(fmu, capsys):
    cases = pd.DataFrame({"zeta_t": np.linspace(0, 0.5, 3000), "v_i": 10.0, "alpha_1_deg": 30.0})
    run_impacts(cases, fmu=fmu, workers=1, progress=True)
    assert "\r" not in capsys.readouterr().err


# -- distributions: truncated, never clipped ---------------------------------------------


@pytest.fixture(scope="module")
def info(fmu):
    return ModelInfo(fmu)


def test_a_normal_law_is_truncated_by_resampling(info):
    d = Distribution("R_en", "normal:0.3:0.3", info)
    n = 200_000
    x = d.draw(n, np.random.default_rng(7))
    assert len(x) == n and (x > 0).all() and (x <= 1).all()
    # Nothing piled on a bound: the smallest and largest values occur once, and as often
    # near each bound as the law says (a clip put 15 % of the draws on 1e-6).
    values, counts = np.unique(x, return_counts=True)
    assert counts.max() == 1
    assert (x < 0.01).mean() < 0.02
    mean, sd = d.truncated_moments()
    assert abs(x.mean() - mean) < 5 * sd / math.sqrt(n)
    assert abs(x.std() - sd) < 5 * sd / math.sqrt(2 * n)
    # The truncated law differs from the untruncated one: mean 0.3 would be wrong.
    assert mean > 0.3 + 10 * sd / math.sqrt(n)
    assert d.rejected > 0.1 * n  # about 16 % of the draws fell below 0 and were redrawn
    # A seeded draw is repeatable.
    assert np.array_equal(Distribution("R_en", "normal:0.3:0.3", info).draw(1000, np.random.default_rng(1)),
                          Distribution("R_en", "normal:0.3:0.3", info).draw(1000, np.random.default_rng(1)))


def test_distributions_out_of_range_are_refused_before_sampling(info):
    with pytest.raises(InputError, match="HI = 1.2"):
        Distribution("zeta_t", "uniform:0.1:1.2", info)
    with pytest.raises(InputError, match=r"\[0, 1\)"):
        Distribution("zeta_t", "1.5", info)
    with pytest.raises(InputError, match="only"):
        Distribution("R_en", "normal:-5:0.1", info)
    with pytest.raises(InputError, match="SD must be > 0"):
        Distribution("R_en", "normal:0.3:0", info)
    assert Distribution("zeta_t", "0.999", info).draw(3, np.random.default_rng(0)).tolist() == [0.999] * 3


def test_monte_carlo_reports_what_was_drawn(fmu, tmp_path):
    r = run_study("monte-carlo", out=tmp_path, fmu=fmu, quiet=True, cases=400, seed=3, rules="given", workers=1,
                  distributions={"R_en": "normal:0.3:0.3"})
    draws = r["draws"].set_index("quantity")
    assert draws.loc["R_en", "law"] == "normal(0.3, 0.3) truncated to (0, 1] by resampling"
    assert draws.loc["R_en", "rejected_by_truncation"] > 0 and draws.loc["R_en", "min"] > 0
    assert r["table"].R_en.min() == draws.loc["R_en", "min"]
    assert (tmp_path / "monte_carlo_draws.csv").exists()
    # Each quantity named as the table's column.
    assert set(draws.index) <= set(r["table"].columns) and "alpha_1_deg" in draws.index
    assert r["summary"].refused.iloc[0] == 0 and r["summary"].simulated.iloc[0] == 400


def test_refusals_without_messages_are_still_error_rows(fmu):
    cases = pd.DataFrame({"tangential_damping": "target_R_et", "R_et_target": 0.0, "target_unreachable": "refuse", "R_en": 0.3,
                          "k_t": [1e5, 1e6], "phi_deg": 90.0, "v_i": 10.0, "alpha_1_deg": 30.0})
    loud = run_impacts(cases, fmu=fmu, workers=1)
    quiet = run_impacts(cases, fmu=fmu, workers=1, messages=False)
    assert loud.error.isna().tolist() == quiet.error.isna().tolist() == [True, False]
    assert "R_et_target" in loud.error[1]
    assert "refused the case at initialization" in quiet.error[1] and "messages=True" in quiet.error[1]
    assert quiet.R_et_last[0] == loud.R_et_last[0] and math.isnan(quiet.R_et_last[1])
    # The runner's messages come back on for the next batch.
    again = run_impacts(cases, fmu=fmu, workers=1)
    assert again.error[1] == loud.error[1]


# -- the review of the study package (issue 21, second round) ----------------------------


def assert_one_line_exit_2(code, captured, *words):
    assert code == 2, captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert "Traceback" not in captured.err


@pytest.mark.parametrize("name", ["table1", "all"])
def test_an_empty_out_is_refused_and_nothing_is_written(name, fmu, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, captured = run_cli([name, "--out", "", "--fmu", fmu, "--quiet"], capsys)
    assert_one_line_exit_2(code, captured, "--out ''", "empty")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["table1", "all"])
def test_the_filesystem_root_is_refused_as_out(name, fmu, capsys):
    code, captured = run_cli([name, "--out", "/", "--fmu", fmu, "--quiet"], capsys)
    assert_one_line_exit_2(code, captured, "--out /", "filesystem root")


def test_all_builds_its_subfolders_with_pathlib():
    from point_mass_impact.studies.__main__ import _out, parser

    args = parser().parse_args(["all", "--out", "results/"])
    assert _out(args, "table1") == __import__("pathlib").Path("results") / "table1"


def test_an_unguarded_script_gets_one_clear_error_not_broken_process_pool(fmu, tmp_path):
    script = tmp_path / "unguarded.py"
    script.write_text(
        "from point_mass_impact import batch, run_impacts\n"
        "batch.MIN_PARALLEL_CASES = 8\n"
        f"r = run_impacts({{'v_i': [10.0] * 600, 'alpha_1_deg': 30.0}}, fmu={fmu!r}, workers=2, progress=False)\n"
        "print('ran', len(r))\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert done.returncode != 0
    assert "BrokenProcessPool" not in done.stderr, done.stderr
    assert 'if __name__ == "__main__":' in done.stderr.strip().splitlines()[-1], done.stderr
    assert "ran" not in done.stdout


def test_monte_carlo_says_which_side_of_the_target_a_clamped_r_et_lies(fmu, tmp_path, capsys):
    # with_cap: the impact itself is solved, so R_et_last is the R_et the status speaks of (under
    # stick it is eq. (19)'s, which a sliding impact does not follow).
    r = run_study("monte-carlo", out=tmp_path / "m", fmu=fmu, cases=400, seed=3, workers=1, rules="target_R_et", target_models="with_cap",
                  target=0.0)
    said = capsys.readouterr().out
    assert "with the target above the reachable range, R_et below it" in said, said
    assert "above the target)" not in said
    res = r["results"][("target_R_et", "with_cap")]
    above = res[res.target_status == "nearest_above"]
    below = res[res.target_status == "nearest_below"]
    assert len(above) > 0
    # nearest_above: the target (0) is above every reachable R_et, so R_et is below it: backward.
    assert (above.R_et_last < 0).all() and (below.R_et_last > 0).all()
    assert (above.R_et_last < -1e-9).sum() == len(above)
    summary = r["summary"].iloc[0]
    assert summary.target_above_range == len(above) and summary.target_below_range == len(below)


#: The review's command lines that ran (exit 0) or tracebacked: each exits 2 with one line.
REVIEW_REFUSED = [
    (["monte-carlo", "--k-ratio-dist", "loguniform:1e-12:1e-6", "--cases", "200", "--rules", "given"],
     ["--k-ratio-dist loguniform:1e-12:1e-6", "LO = 1e-12", "outside the allowed range [1e-9, 1e9]"]),
    (["monte-carlo", "--separation", "force", "--R-en-dist", "uniform:0.05:0.6"],
     ["--R-en-dist uniform:0.05:0.6", "LO = 0.05", "the FMU refuses", "0.135335"]),
    (["monte-carlo", "--separation", "force", "--R-en-dist", "0.1"], ["--R-en-dist 0.1", "the FMU refuses", "0.135335"]),
    (["monte-carlo", "--separation", "force", "--R-en-dist", "normal:0.3:0.05"],
     ["--R-en-dist normal:0.3:0.05", "the FMU refuses MEAN - 6 SD", "0.135335"]),
    # (normal:1e-9:1e-9 was refused by the FMU at MEAN - 6 SD; truncated to the FMU's range
    # [1e-9, 1e9], the package now knows, it is a valid law.)
    (["monte-carlo", "--k-ratio-dist", "normal:2e9:1"], ["--k-ratio-dist normal:2e9:1", "less than 1e-300", "[1e-9, 1e9]"]),
    (["incidence", "--rules", "given", "--target", "0.5", "--target-models", "with_cap", "--target-unreachable", "nearest"],
     ["--target, --target-models, --target-unreachable", "no effect with --rules given", "target_R_et and rigid_body_per_impact"]),
    (["monte-carlo", "--rules", "given", "--target-models", "with_cap", "--target", "0.5"],
     ["--target, --target-models", "no effect with --rules given"]),
    (["rockfall", "--rules", "given,equal_to_normal", "--target", "0.2"], ["--target has no effect", "target_R_et"]),
    (["monte-carlo", "--R-en-dist", ""], ["--R-en-dist ''", "empty", "uniform:LO:HI"]),
    (["incidence", "--phi-deg", "nan"], ["--phi-deg 'nan' is not a number", "[0, 90] deg"]),
    (["incidence", "--phi-deg", "thirty"], ["--phi-deg 'thirty' is not a number", "[0, 90] deg"]),
    (["incidence", "--phi-deg", "inf"], ["--phi-deg inf deg is out of range", "[0, 90] deg"]),
    (["monte-carlo", "--cases", "abc"], ["--cases 'abc' is not a number", "[1, 100000000]"]),
    (["monte-carlo", "--cases", "2.5"], ["--cases 2.5 is not a whole number", "[1, 100000000]"]),
    (["table1", "--resolution", "many"], ["--resolution 'many' is not a number", "[2, 2000]"]),
    (["incidence", "--step-deg", "0"], ["--step-deg 0 deg is out of range", "[0.01, 89] deg"]),
    (["incidence", "--cases", "5"], ["--cases does not apply to incidence", "--step-deg"]),
    (["table1", "--workers", "two"], ["--workers two is not a whole number", ">= 1"]),
    (["table1", "--workers", "1.5"], ["--workers 1.5 is not a whole number", ">= 1"]),
]


@pytest.mark.parametrize("argv,words", REVIEW_REFUSED, ids=[" ".join(a) for a, _ in REVIEW_REFUSED])
def test_the_reviews_refusals_exit_2_with_one_line_and_write_nothing(argv, words, fmu, tmp_path, capsys):
    out = tmp_path / "out"
    code, captured = run_cli(argv + ["--out", str(out), "--fmu", fmu], capsys)
    assert_one_line_exit_2(code, captured, *words)
    assert captured.out == "" and not out.exists()


def test_incidence_lists_exactly_the_options_it_accepts(fmu, tmp_path, capsys):
    from point_mass_impact.studies import incidence

    code, captured = run_cli(["incidence", "--seed", "1", "--out", str(tmp_path / "o"), "--fmu", fmu], capsys)
    listed = captured.err.split("its options: ")[1].strip().split(", ")
    accepted = {a.option_strings[0] for a in __import__("point_mass_impact.studies.__main__", fromlist=["parser"]).parser()._actions
                if a.option_strings}
    assert set(listed) <= accepted, set(listed) - accepted
    assert len(listed) == len(incidence.OPTIONS)


def test_a_refusal_during_the_run_leaves_no_folder(fmu, tmp_path, capsys):
    out = tmp_path / "new" / "rockfall"
    code, captured = run_cli(["rockfall", "--target-unreachable", "refuse", "--target-models", "with_cap", "--rules",
                              "target_R_et,given", "--out", str(out), "--fmu", fmu], capsys)
    assert code == 2 and "Traceback" not in captured.err
    assert "writing into" not in captured.out
    assert not (tmp_path / "new").exists()
    # A folder that was there before the run stays.
    out.mkdir(parents=True)
    run_cli(["rockfall", "--target-unreachable", "refuse", "--target-models", "with_cap", "--rules", "target_R_et,given", "--out",
             str(out), "--fmu", fmu, "--quiet"], capsys)
    assert out.is_dir()


def test_an_unreachable_scheduler_leaves_no_folder(fmu, tmp_path, capsys, monkeypatch):
    import dask

    out = tmp_path / "t"
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        code, captured = run_cli(["table1", "--scheduler", "tcp://127.0.0.1:1", "--out", str(out), "--fmu", fmu, "--quiet"], capsys)
    assert code == 2 and "Traceback" not in captured.err and len(captured.err.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.parametrize("argv,words", [(["--cases", "0"], ["--cases 0", ">= 1"]), (["--workers", "0"], ["--workers 0", ">= 1"]),
                                        (["--cases", "ten"], ["--cases ten", ">= 1"])])
def test_bench_refuses_bad_options_up_front(argv, words, fmu, capsys):
    from pmi import bench_script

    bench = bench_script("studies_batch")

    with pytest.raises(SystemExit) as exit_:
        bench.main(argv + ["--fmu", fmu])
    assert_one_line_exit_2(exit_.value.code, capsys.readouterr(), *words)
    assert capsys.readouterr().out == ""


@pytest.mark.parametrize("script", ["studies_batch.py", "simulate_fmu.py"])
def test_bench_scripts_run_as_the_readme_says(script, fmu):
    """benches/*.py run with the venv's Python from the checkout (outside the installed
    package): --help works, and a bad option is one line, exit 2, naming the script."""
    from pmi import ROOT

    path = ROOT / "benches" / script
    ok = subprocess.run([sys.executable, str(path), "--help"], capture_output=True, text=True, cwd=ROOT)
    assert ok.returncode == 0 and f"usage: benches/{script}" in ok.stdout, ok.stderr
    bad = subprocess.run([sys.executable, str(path), "--no-such-option"], capture_output=True, text=True, cwd=ROOT)
    assert bad.returncode == 2 and f"benches/{script}" in bad.stderr and "Traceback" not in bad.stderr, bad.stderr


def test_a_good_rows_error_is_none_in_a_mixed_batch(fmu):
    for cases in (pd.DataFrame({"v_i": [10.0, -1.0], "alpha_1_deg": 30.0}), {"v_i": [10.0, -1.0], "alpha_1_deg": 30.0},
                  pd.DataFrame({"v_i": [10.0, 5.0], "alpha_1_deg": 30.0})):
        r = run_impacts(cases, fmu=fmu, workers=1, progress=False)
        assert r.error.dtype == object
        assert r.error[0] is None
        assert r.error.notna().sum() == (np.asarray(cases["v_i"]) < 0).sum()


def test_trajectory_refuses_several_values(fmu):
    from point_mass_impact.trajectory import TrajectoryError

    with pytest.raises(TrajectoryError, match=r"R_en: trajectory simulates one case.*\[0.3, 0.5\]"):
        trajectory({"R_en": [0.3, 0.5]}, 0.01, 0.001, fmu=fmu)
    with pytest.raises(TrajectoryError, match="not a list or array"):
        trajectory({"v_i": np.array([10.0]), "alpha_1_deg": 30.0}, 0.01, 0.001, fmu=fmu)


def test_booleans_are_not_numbers(fmu):
    from point_mass_impact.trajectory import TrajectoryError

    with pytest.raises(ValueError, match="workers = True"):
        run_impacts({"v_i": 10.0, "alpha_1_deg": 30.0}, fmu=fmu, workers=True)
    with pytest.raises(ValueError, match=r"column R_en: True is a boolean, not a number \(allowed \(0, 1\]\)"):
        run_impacts({"R_en": True, "v_i": 10.0, "alpha_1_deg": 30.0}, fmu=fmu, workers=1)
    with pytest.raises(ValueError, match="column R_en holds booleans"):
        run_impacts({"R_en": [True, False], "v_i": 10.0, "alpha_1_deg": 30.0}, fmu=fmu, workers=1)
    r = run_impacts({"R_en": [True, 0.5], "v_i": 10.0, "alpha_1_deg": 30.0}, fmu=fmu, workers=1, progress=False)
    assert r.error[0] == "R_en = True is not a number (allowed (0, 1])" and r.error[1] is None
    with pytest.raises(ValueError, match="stop_time = True"):
        trajectory({}, True, 0.001, fmu=fmu)
    with pytest.raises(TrajectoryError, match="R_en: True is a boolean"):
        trajectory({"R_en": True}, 0.01, 0.001, fmu=fmu)


def test_infinite_values_name_the_users_column_and_range(fmu):
    r = run_impacts({"v_i": [10.0, math.inf], "alpha_1_deg": 30.0, "duration": [math.inf, 0.01]}, fmu=fmu, workers=1, progress=False)
    assert r.error[0] == "duration = inf s is out of range: allowed (0, inf) s"
    assert r.error[1] == "v_i = inf m/s is out of range: allowed [0, inf) m/s"
    with pytest.raises(ValueError, match=r"v_i = inf m/s is out of range: allowed \[0, inf\) m/s"):
        run_impacts({"v_i": math.inf, "alpha_1_deg": 30.0}, fmu=fmu, workers=1)
    with pytest.raises(ValueError, match=r"k_t = inf N/m is out of range"):
        run_impacts({"k_t": math.inf, "v_i": 10.0, "alpha_1_deg": 30.0}, fmu=fmu, workers=1)


def test_table1_under_force_says_where_r_et_is_positive(fmu, tmp_path, capsys):
    run_study("table1", out=tmp_path / "t", fmu=fmu, separation="force", resolution=2, workers=1)
    said = capsys.readouterr().out
    line = [x for x in said.splitlines() if "R_et > 0 in" in x][0]
    assert not line.rstrip().endswith(":")
    assert line.strip() == "R_et > 0 in no cell" or "by region: (" in line


def test_monte_carlo_csv_reads_back_with_one_type_per_column(fmu, tmp_path):
    import warnings

    run_study("monte-carlo", out=tmp_path / "m", fmu=fmu, quiet=True, cases=60_000, seed=1, workers=1, rules="given,target_R_et",
              target_models="stick", table="csv")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        t = pd.read_csv(tmp_path / "m" / "monte_carlo.csv")
    assert set(t.target_model) == {"none", "stick"}
