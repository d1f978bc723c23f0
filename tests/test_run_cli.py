"""``altplan run`` end to end on the 2-link URDF study (tests/studies/planar2.yaml).

planar2 suits this: a t_f = 1 s or 2 s case costs < 0.1 s (equalize) / ~1 s (shortest), both
joints are gravity-loaded, so both objectives are meaningful (shortest reaches ~20x the
equalized AF with torques on their limits) and the recommendation has a real choice.

Runs (each a real ``python -m altplan.cli run`` in a subprocess, module-scoped and shared):
* ``both``:   --objective both --cycle-times 1,2 --no-pdf     (schema, CSVs, recommendation)
* ``again``:  the same command into another OUTDIR            (run-to-run determinism)
* ``eq_pdf``: --objective equalize --cycle-times 1, with PDF   (objective filter, report.pdf)
In-process ``altplan.cli.main`` is used for bad studies and for the failing-report run
(monkeypatched ``altplan.report.write_report``).
"""

import copy
import json
import math
import platform
import re
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

import numpy as np
import pytest
import yaml

import altplan.report
from altplan import document
from altplan.cli import main
from altplan.study import sha256
from reliability.acceleration import acceleration_factor

ROOT = Path(__file__).resolve().parents[1]
STUDY_REL = "tests/studies/planar2.yaml"
STUDY = ROOT / STUDY_REL
URDF = ROOT / "tests" / "robots" / "planar2.urdf"
DOCS = ROOT / "docs" / "results.md"
DOF = 2
RPM = 2 * math.pi / 60


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "altplan.cli", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=300)


def _run(outdir, *extra):
    proc = _cli("run", STUDY_REL, "-o", str(outdir), *extra)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    return json.loads((outdir / "results.json").read_text()), proc


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    out = tmp_path_factory.mktemp("both") / "out"
    doc, proc = _run(out, "--objective", "both", "--cycle-times", "1,2", "--no-pdf")
    return out, doc, proc


@pytest.fixture(scope="module")
def again(tmp_path_factory):
    out = tmp_path_factory.mktemp("again") / "out"
    doc, _ = _run(out, "--objective", "both", "--cycle-times", "1,2", "--no-pdf")
    return out, doc


@pytest.fixture(scope="module")
def eq_pdf(tmp_path_factory):
    out = tmp_path_factory.mktemp("eq_pdf") / "out"
    doc, _ = _run(out, "--objective", "equalize", "--cycle-times", "1")
    return out, doc


# ------------------------------------------------------------------ results.json schema

TOP_KEYS = {"study", "description", "provenance", "inputs", "recommended",
            "sample_size_tradeoff", "cases"}
PROVENANCE_KEYS = {"altplan_version", "git_commit", "study_file", "study_sha256", "robot_file",
                   "robot_sha256", "versions", "run_date", "wall_s", "jobs", "host_cores",
                   "robot_yaml_file", "robot_yaml_sha256", "input_files"}
JOINT_KEYS = {"name", "q_min_deg", "q_max_deg", "qd_max_rpm", "tau_max_Nm", "tau_rate_Nm",
              "speed_rate_rpm", "alpha", "gearbox", "life_h", "life_p", "weibull_beta",
              "torque_margin", "torque_rate_max_Nm_s", "start_deg", "end_deg", "limit_sources",
              "tau_max_robot_Nm", "peak_torque_Nm", "momentary_torque_Nm", "avg_torque_max_Nm",
              "avg_speed_max_rpm", "gearbox_source"}
CASE_KEYS = {"t_f_s", "objective", "converged", "feasible", "message", "iterations", "nfev",
             "njev", "wall_s", "af_initial", "af_optimal", "af_mean", "af_std", "af_cv",
             "af_initial_mean", "af_initial_std", "af_initial_cv", "peak_torque_ratio",
             "peak_speed_ratio", "angle_margin_deg", "peak_torque_rate_Nm_s", "violations",
             "avg_torque_Nm", "avg_speed_rpm",
             "active_limits", "T_n_h", "T_accel_h", "test_hours", "cycles", "calendar_days",
             "history", "trajectory_csv", "initial_trajectory_csv"}
PER_JOINT = ["af_initial", "af_optimal", "peak_torque_ratio", "peak_speed_ratio",
             "angle_margin_deg", "peak_torque_rate_Nm_s", "T_n_h", "T_accel_h"]


def _all_keys(obj, out=None):
    out = set() if out is None else out
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.add(k)
            _all_keys(v, out)
    elif isinstance(obj, list):
        for v in obj:
            _all_keys(v, out)
    return out


PLAN_ONLY_KEYS = {"T_hi_h", "T_lo_h", "T_nominal_h", "beta_hi", "beta_lo", "date", "final",
                  "hours", "test_h", "units"}


def test_every_key_of_the_docs_is_written(both):
    """Guard against drift: every "key": named in docs/results.md appears in results.json."""
    _, doc, _ = both
    block = DOCS.read_text().split("```jsonc", 1)[1].split("```", 1)[0]
    documented = set(re.findall(r'"(\w+)"\s*:', block))
    assert len(documented) > 60
    if not doc["inputs"]["assumptions"]:  # planar2 lists none: no item/value/source entries
        documented -= {"item", "value"}
    if not doc["inputs"]["workcell"]["checked"]:  # planar2 has no collision geometry
        documented -= {"box_m", "ignored", "pair", "pairs", "pairs_checked", "payload_shape",
                       "class", "min_m", "t_s"}  # the last three: clearance_by_class entries
        assert doc["inputs"]["workcell"]["why"]
    if all(c["closest_together"] is None for c in doc["cases"]):  # found: not searched together
        documented -= {"ratio", "apart"}
    if all(c["ceiling_together"] is None for c in doc["cases"]):  # found: no ceiling searched
        documented -= {"held_apart"}
    if all(c["payload_lever"] is None for c in doc["cases"]):  # found: no payload path
        documented -= {"offset_m", "factor_found", "offset_found_m", "steps", "factor", "found",
                       "iterations"} - _all_keys(doc)
    if not any("control_points_per_joint" in c for c in doc["cases"]):  # no joint refined
        documented -= {"control_points_per_joint"}
    if doc["inputs"]["motion"]["cycle_time_search"] is None:  # a list of cycle times
        documented -= {"min_s", "max_s", "resolution_s", "coarse_points", "method"}
    # planar2 plans zero failures, one beta, no prior hours and no inspections: the keys of
    # those (written by tests/test_plan.py's run) are not in its results.json
    documented -= PLAN_ONLY_KEYS
    missing = documented - _all_keys(doc)
    assert not missing, f"documented but not written: {sorted(missing)}"


def test_results_json_schema(both):
    _, doc, _ = both
    assert TOP_KEYS <= set(doc)
    assert doc["study"] == "planar2" and isinstance(doc["description"], str)
    prov = doc["provenance"]
    assert PROVENANCE_KEYS <= set(prov)
    assert {"python", "drake", "scipy", "numpy"} <= set(prov["versions"])
    assert prov["study_file"] == STUDY_REL
    assert prov["study_sha256"] == sha256(STUDY)
    assert (STUDY.parent / prov["robot_file"]).resolve() == URDF  # relative to the study
    files = {f["role"]: f for f in prov["input_files"]}
    assert files["study"]["sha256"] == sha256(STUDY) and files["URDF"]["sha256"] == sha256(URDF)
    assert not any(Path(f["path"]).is_absolute() for f in prov["input_files"])
    assert prov["robot_sha256"] == sha256(URDF)
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d.*", prov["run_date"])
    assert prov["wall_s"] > 0 and prov["jobs"] >= 1 and prov["host_cores"] >= 1

    inp = doc["inputs"]
    assert {"robot", "joints", "reliability", "motion", "assumptions"} <= set(inp)
    assert {"name", "source", "dof", "payload", "total_mass_kg", "model_notes"} <= set(inp["robot"])
    assert inp["robot"]["dof"] == DOF and inp["robot"]["source"] == "urdf"
    assert len(inp["joints"]) == DOF
    for j in inp["joints"]:
        assert JOINT_KEYS <= set(j), JOINT_KEYS - set(j)
        assert j["torque_rate_max_Nm_s"] is None and j["torque_margin"] == 1.0
    assert [j["name"] for j in inp["joints"]] == ["shoulder", "elbow"]
    assert inp["reliability"] == {"confidence": 0.9, "samples": 1, "duty_h_per_day": 20,
                                  "max_calendar_days": 100000, "failures_allowed": 0,
                                  "size_at": "nominal", "prior_units": [],
                                  "failure_criteria": [], "inspection_every_h": None,
                                  "start_date": None}
    assert {"control_points", "spline_order", "dt_s", "cycle_times_s", "objectives"} <= \
        set(inp["motion"])
    assert inp["motion"]["cycle_times_s"] == [1.0, 2.0]
    assert inp["motion"]["objectives"] == ["equalize", "shortest"]
    assert isinstance(inp["assumptions"], list)

    cases = doc["cases"]
    assert [(c["t_f_s"], c["objective"]) for c in cases] == [
        (1.0, "equalize"), (1.0, "shortest"), (2.0, "equalize"), (2.0, "shortest")]
    for c in cases:
        assert CASE_KEYS <= set(c), CASE_KEYS - set(c)
        for key in PER_JOINT:
            assert len(c[key]) == DOF, key
        assert isinstance(c["converged"], bool) and isinstance(c["feasible"], bool)
        assert isinstance(c["cycles"], int) and isinstance(c["iterations"], int)
        assert set(c["history"]) >= {"objective", "af"}
        assert len(c["history"]["objective"]) == len(c["history"]["af"]) >= 1
        assert all(len(a) == DOF for a in c["history"]["af"])
        af = np.array(c["af_optimal"])
        assert c["af_mean"] == pytest.approx(af.mean(), rel=1e-12)
        assert c["af_std"] == pytest.approx(af.std(), rel=1e-9, abs=1e-15)
        assert c["af_cv"] == pytest.approx(af.std() / af.mean(), rel=1e-9, abs=1e-15)
        af0 = np.array(c["af_initial"])
        assert c["af_initial_mean"] == pytest.approx(af0.mean(), rel=1e-12)
        assert c["af_initial_cv"] == pytest.approx(af0.std() / af0.mean(), rel=1e-9)
        # Eq. (11) and the plan: T_accel = T_n / AF, the slowest joint governs
        T_acc = np.array(c["T_n_h"]) / af
        np.testing.assert_allclose(c["T_accel_h"], T_acc, rtol=1e-12)
        assert c["test_hours"] == pytest.approx(T_acc.max(), rel=1e-12)
        assert abs(c["cycles"] - c["test_hours"] * 3600 / c["t_f_s"]) <= 2  # exact: below
        assert c["calendar_days"] == pytest.approx(c["test_hours"] / 20, rel=1e-12)
        assert c["violations"] == [] and c["feasible"] and c["converged"]
        assert c["trajectory_csv"] == f"trajectories/tf_{c['t_f_s']:g}_{c['objective']}.csv"
        assert c["initial_trajectory_csv"] == f"trajectories/tf_{c['t_f_s']:g}_initial.csv"

    table = doc["sample_size_tradeoff"]
    assert [(r["n"], r["r"]) for r in table] == [(n, r) for r in (0, 1, 2)
                                                 for n in range(r + 1, 11)]
    for r in table:
        assert {"n", "r", "T_n_h", "test_hours", "cycles", "calendar_days"} <= set(r)
        assert len(r["T_n_h"]) == DOF
    for f in (0, 1, 2):
        hours = [r["test_hours"] for r in table if r["r"] == f]
        assert all(a > b for a, b in zip(hours, hours[1:]))  # more samples, shorter test
    rows = [r for r in table if r["r"] == 0]
    rec = cases[doc["recommended"]["index"]]
    assert rows[0]["test_hours"] == pytest.approx(rec["test_hours"], rel=1e-12)


def test_provenance_names_the_drake_version(both):
    _, doc, _ = both
    assert doc["provenance"]["versions"]["drake"] == version("drake")


def test_provenance_versions_of_numpy_scipy(both):
    _, doc, _ = both
    v = doc["provenance"]["versions"]
    assert v["numpy"] == np.__version__
    assert v["scipy"] == version("scipy")
    assert v["python"] == ".".join(map(str, sys.version_info[:3]))
    # the fast path's and the clearance's libraries, and the SIMD level rounding depends on
    assert v["pin"] == version("pin") and v["coal"] == version("coal")
    assert v["cpu"].startswith(platform.machine() + " ") and len(v["cpu"].split()) == 2
    # and whether numpy's loops and OpenBLAS's kernels are the held ones (altplan/kernels.py)
    assert v["kernels"] == document.kernels() and v["kernels"].split()[1] == v["cpu"].split()[1] + ","


def test_cycles_never_stop_short(both):
    """docs: cycles = ceil(test_hours * 3600 / t_f): the planned cycles cover test_hours."""
    _, doc, _ = both
    short = [(c["t_f_s"], c["objective"], c["cycles"], c["test_hours"] * 3600 / c["t_f_s"])
             for c in doc["cases"] if c["cycles"] * c["t_f_s"] < c["test_hours"] * 3600]
    assert not short, short


# ------------------------------------------------------------------ trajectory CSVs

HEADER = ("t_s,shoulder_rad,elbow_rad,shoulder_rad_s,elbow_rad_s,shoulder_rad_s2,elbow_rad_s2,"
          "shoulder_Nm,elbow_Nm")  # the joints by name (issue 19)


def _read_csv(path):
    lines = path.read_text().splitlines()
    return lines[0], np.loadtxt(path, delimiter=",", skiprows=1)


def test_trajectory_csvs_exist_with_header_and_1ms_grid(both):
    out, doc, _ = both
    files = sorted(p.name for p in (out / "trajectories").iterdir())
    assert files == sorted(f"tf_{t}_{o}.csv" for t in (1, 2)
                           for o in ("equalize", "shortest", "initial"))
    joints = doc["inputs"]["joints"]
    for c in doc["cases"]:
        for rel in (c["trajectory_csv"], c["initial_trajectory_csv"]):
            header, data = _read_csv(out / rel)
            assert header == HEADER
            t = data[:, 0]
            assert data.shape == (round(c["t_f_s"] / 1e-3) + 1, 1 + 4 * DOF)
            assert t[0] == 0.0 and t[-1] == pytest.approx(c["t_f_s"], abs=1e-12)
            np.testing.assert_allclose(np.diff(t), 1e-3, rtol=0, atol=1e-9)
            # starts and ends at the study's poses, at rest
            np.testing.assert_allclose(data[0, 1:1 + DOF],
                                       np.radians([j["start_deg"] for j in joints]), atol=1e-9)
            np.testing.assert_allclose(data[-1, 1:1 + DOF],
                                       np.radians([j["end_deg"] for j in joints]), atol=1e-9)
            np.testing.assert_allclose(data[[0, -1], 1 + DOF:1 + 2 * DOF], 0, atol=1e-9)


def test_csv_agrees_with_reported_numbers(both):
    """The CSV is the motion the numbers describe: peaks and AF (Eq. 10) recomputed from it."""
    out, doc, _ = both
    joints = doc["inputs"]["joints"]
    tau_max = np.array([j["tau_max_Nm"] for j in joints])
    qd_max = np.array([j["qd_max_rpm"] for j in joints]) * RPM
    tau_rate = np.array([j["tau_rate_Nm"] for j in joints])
    w_rate = np.array([j["speed_rate_rpm"] for j in joints]) * RPM
    alpha = np.array([j["alpha"] for j in joints])
    for c in doc["cases"]:
        for rel, af_key in ((c["trajectory_csv"], "af_optimal"),
                            (c["initial_trajectory_csv"], "af_initial")):
            _, d = _read_csv(out / rel)
            qd, tau = d[:, 1 + DOF:1 + 2 * DOF].T, d[:, 1 + 3 * DOF:].T
            af = acceleration_factor(qd, tau, alpha, tau_rate, w_rate, 1e-3)
            np.testing.assert_allclose(af, c[af_key], rtol=1e-6)
        _, d = _read_csv(out / c["trajectory_csv"])
        q, qd, tau = d[:, 1:1 + DOF].T, d[:, 1 + DOF:1 + 2 * DOF].T, d[:, 1 + 3 * DOF:].T
        np.testing.assert_allclose(np.abs(tau).max(axis=1) / tau_max, c["peak_torque_ratio"],
                                   rtol=1e-8)
        np.testing.assert_allclose(np.abs(qd).max(axis=1) / qd_max, c["peak_speed_ratio"],
                                   rtol=1e-8)
        assert max(c["peak_torque_ratio"]) <= 1.001 and max(c["peak_speed_ratio"]) <= 1.001
        lo = np.radians([j["q_min_deg"] for j in joints])
        hi = np.radians([j["q_max_deg"] for j in joints])
        np.testing.assert_allclose(np.degrees(np.minimum(q.min(1) - lo, hi - q.max(1))),
                                   c["angle_margin_deg"], atol=1e-6)


# ------------------------------------------------------------------ recommendation, output

def test_recommended_case_is_converged_feasible_and_shortest(both):
    _, doc, proc = both
    cases, rec = doc["cases"], doc["recommended"]
    assert rec is not None
    best = cases[rec["index"]]
    assert (best["t_f_s"], best["objective"]) == (rec["t_f_s"], rec["objective"])
    assert best["converged"] and best["feasible"]
    ok = [c for c in cases if c["converged"] and c["feasible"]]
    assert best["test_hours"] <= min(c["test_hours"] for c in ok) * 1.005  # ties: 0.5 %
    ties = [c for c in ok if c["test_hours"] <= min(x["test_hours"] for x in ok) * 1.005]
    assert best["t_f_s"] == max(c["t_f_s"] for c in ties)  # ties go to the longer t_f
    assert best["objective"] == "shortest"  # here shortest beats equalize by > 10x
    eq = [c for c in cases if c["objective"] == "equalize"]
    assert all(c["test_hours"] > 10 * best["test_hours"] for c in eq)
    assert "recommended: t_f = " in proc.stderr


def test_no_pdf_writes_html_only_and_no_staging_left(both):
    out, _, _ = both
    assert (out / "report.html").is_file()
    assert not (out / "report.pdf").exists()
    assert sorted(p.name for p in out.parent.iterdir()) == ["out"]  # no .out.* staging dir


def test_two_identical_runs_give_identical_numbers(both, again):
    out_a, a, _ = both
    out_b, b = again

    def strip(doc):
        doc = copy.deepcopy(doc)
        for k in ("run_date", "wall_s"):
            doc["provenance"].pop(k)
        for c in doc["cases"]:
            c.pop("wall_s")
            c.pop("ranges_wall_s")
            c.pop("ranges_routes_wall_s")
        return doc

    assert strip(a) == strip(b)
    for c in a["cases"]:
        for rel in (c["trajectory_csv"], c["initial_trajectory_csv"]):
            assert (out_a / rel).read_bytes() == (out_b / rel).read_bytes(), rel


def test_objective_equalize_writes_only_equalize_cases_and_pdf(eq_pdf):
    out, doc = eq_pdf
    assert [(c["t_f_s"], c["objective"]) for c in doc["cases"]] == [(1.0, "equalize")]
    assert doc["inputs"]["motion"]["objectives"] == ["equalize"]
    assert doc["recommended"] == {"t_f_s": 1.0, "objective": "equalize", "index": 0}
    assert sorted(p.name for p in (out / "trajectories").iterdir()) == \
        ["tf_1_equalize.csv", "tf_1_initial.csv"]
    assert (out / "report.html").is_file()
    pdf = (out / "report.pdf").read_bytes()
    assert pdf.startswith(b"%PDF") and len(pdf) > 1000


# ------------------------------------------------------------------ failures leave nothing

def _bad_study(tmp_path, mutate):
    data = yaml.safe_load(STUDY.read_text())
    data["robot"]["urdf"] = str(URDF)  # the copy lives elsewhere
    mutate(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _del(*keys):
    def f(d):
        for k in keys[:-1]:
            d = d[k]
        del d[keys[-1]]
    return f


def _put(value, *keys):
    def f(d):
        for k in keys[:-1]:
            d = d[k]
        d[keys[-1]] = value
    return f


@pytest.mark.parametrize("mutate, field", [
    (_put(1.5, "reliability", "confidence"), "reliability.confidence"),
    (_put(500, "joints", 1, "tau_max_Nm"), "joints[1].tau_max_Nm"),  # URDF effort: 50 N m
    (_del("motion"), "motion"),
], ids=["confidence 1.5", "tau_max beyond the URDF", "missing motion"])
def test_bad_study_exits_2_one_line_no_outdir(tmp_path, capsys, mutate, field):
    study = _bad_study(tmp_path, mutate)
    out = tmp_path / "out"
    rc = main(["run", str(study), "-o", str(out), "--no-pdf"])
    captured = capsys.readouterr()
    assert rc == 2
    err = captured.err
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert err.startswith("altplan: error: ") and field in err, err
    assert "Traceback" not in err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]


def test_bad_study_subprocess(tmp_path):
    study = _bad_study(tmp_path, _put(1.5, "reliability", "confidence"))
    out = tmp_path / "out"
    proc = _cli("run", str(study), "-o", str(out))
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "reliability.confidence" in proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""
    assert not out.exists()


def _failing_report(*args, **kwargs):
    raise RuntimeError("report renderer exploded")


def _run_with_failing_report(out, capsys):
    try:
        rc = main(["run", STUDY_REL, "-o", str(out), "--objective", "equalize",
                   "--cycle-times", "1", "--no-pdf", "--jobs", "1"])
    except RuntimeError as exc:
        assert "exploded" in str(exc)
    else:
        assert rc != 0, "a run whose report failed must not report success"
    # the failure came late: the case was optimized before the report step
    assert "[1/1] t_f = 1 s equalize FOUND" in capsys.readouterr().err


def test_failing_report_leaves_no_outdir(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    monkeypatch.setattr(altplan.report, "write_report", _failing_report)
    out = tmp_path / "out"
    _run_with_failing_report(out, capsys)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # no staging folder either


def test_failing_report_keeps_previous_outdir_untouched(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    monkeypatch.setattr(altplan.report, "write_report", _failing_report)
    out = tmp_path / "out"
    (out / "trajectories").mkdir(parents=True)
    (out / "results.json").write_text('{"old": true}')
    (out / "trajectories" / "old.csv").write_text("t_s\n0\n")
    _run_with_failing_report(out, capsys)
    assert json.loads((out / "results.json").read_text()) == {"old": True}
    assert sorted(p.name for p in out.iterdir()) == ["results.json", "trajectories"]
    assert [p.name for p in (out / "trajectories").iterdir()] == ["old.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
