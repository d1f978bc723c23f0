"""The design search (issue 9): cycle time and control points chosen by the tool.

Unit tests of the bisection rule (:func:`altplan.search.refine`) and one end-to-end search on the
two-link arm (tests/studies/planar2_search.yaml: t_f in [1, 3] s, m = 6 and 10).
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from altplan.schema import MotionSpec
from altplan.search import COARSE_POINTS, Point, first_points, first_times, refine, resolution_s

ROOT = Path(__file__).resolve().parents[1]
STUDY = "tests/studies/planar2_search.yaml"


def _spec(**kw):
    return MotionSpec(**{"cycle_times_s": {"min_s": 2, "max_s": 10}, **kw})


def test_coarse_grid_and_default_resolution():
    spec = _spec(control_points=[10, 15], starts=2)
    assert first_times(spec) == [2.0, 4.0, 6.0, 8.0, 10.0]
    assert resolution_s(spec) == 0.5
    pts = first_points(spec)
    assert len(pts) == 2 * 2 * COARSE_POINTS
    assert {p.series for p in pts} == {(10, 0), (10, 1), (15, 0), (15, 1)}
    # a command-line list replaces the search
    assert first_times(spec, [3, 2, 3]) == [2.0, 3.0]


def test_a_list_is_solved_as_given():
    spec = MotionSpec(cycle_times_s=[3, 2], control_points=12)
    assert not spec.searched
    assert first_points(spec) == [Point(12, 0, 2.0), Point(12, 0, 3.0)]


def test_refine_bisects_towards_the_best_until_the_resolution():
    falling = {2.0: 0.5, 4.0: 0.4, 6.0: 0.3}
    assert refine(falling, 0.25, 0.01) == [3.0]
    falling[3.0] = 0.45
    assert refine(falling, 0.25, 0.01) == [2.5]
    falling.update({2.5: 0.47, 2.25: 0.49})
    assert refine(falling, 0.25, 0.01) == []  # 2 s and 2.25 s are 0.25 s apart: done


def test_refine_an_interior_best_on_both_sides():
    assert refine({2.0: 0.1, 4.0: 0.3, 6.0: 0.2}, 0.25, 0.01) == [3.0, 5.0]


def test_refine_skips_unfound_and_prefers_the_longer_cycle_time_on_a_tie():
    assert refine({2.0: None, 4.0: None}, 0.25, 0.01) == []
    # 0.2 and 0.2005 are within 0.5 %: the longer t_f (4 s) is the best
    assert refine({2.0: 0.2005, 4.0: 0.2, 6.0: None}, 0.25, 0.01) == [3.0, 5.0]


def test_refine_midpoints_stay_on_the_sampling_grid():
    new = refine({2.0: 0.3, 2.03: 0.1}, 0.01, 0.01)
    assert new == [2.01] or new == [2.02]


@pytest.fixture(scope="module")
def searched(tmp_path_factory):
    out = tmp_path_factory.mktemp("search") / "out"
    proc = subprocess.run([sys.executable, "-m", "altplan.cli", "run", STUDY, "-o", str(out),
                           "--jobs", "2", "--no-pdf"], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    assert proc.returncode in (0, 1), proc.stderr[-3000:]
    return out, json.loads((out / "results.json").read_text()), proc.stderr


def test_search_cases_cover_every_series_and_converge_to_the_resolution(searched):
    _, doc, _ = searched
    cases = doc["cases"]
    srch = doc["inputs"]["motion"]["cycle_time_search"]
    assert srch["min_s"] == 1 and srch["max_s"] == 3 and srch["resolution_s"] == 0.25
    for m in (6, 10):
        mine = [c for c in cases if c["control_points"] == m]
        times = sorted({c["t_f_s"] for c in mine})
        assert {1.0, 1.5, 2.0, 2.5, 3.0} <= set(times)
        assert all(1.0 <= t <= 3.0 for t in times)
        found = {c["t_f_s"]: 1 / max(c["T_accel_h"]) for c in mine
                 if c["equal_life"] == "found"}
        assert found, f"m = {m}: no equal-life case"
        best = max(found, key=lambda t: (found[t], t))
        i = times.index(best)
        # the bisection stopped: the best's neighbours are no farther than the resolution
        for k in (i - 1, i + 1):
            if 0 <= k < len(times):
                assert abs(times[k] - best) <= 0.25 + 1e-9, (m, best, times)


def test_search_recommends_the_shortest_test_over_all_cases(searched):
    _, doc, _ = searched
    cases = doc["cases"]
    found = [c for c in cases if c["equal_life"] == "found"]
    rec = cases[doc["recommended"]["index"]]
    assert rec["test_hours"] <= min(c["test_hours"] for c in found) * 1.005
    assert doc["recommended"]["t_f_s"] == rec["t_f_s"]


def test_search_bounds_are_computed_at_each_series_best(searched):
    _, doc, _ = searched
    for m in (6, 10):
        mine = [c for c in doc["cases"] if c["control_points"] == m and
                c["objective"] == "shortest"]
        with_bound = [c for c in mine if c["bound"] is not None]
        assert len(with_bound) == 1, [(c["t_f_s"], c["bound"]) for c in mine]
        c = with_bound[0]
        assert c["equal_life"] == "found" and 0 < c["bound_fraction"] <= 1 + 1e-9


def test_search_files_name_m_and_the_report_shows_each_m(searched):
    out, doc, _ = searched
    for c in doc["cases"]:
        name = Path(c["trajectory_csv"]).name
        assert f"_m{c['control_points']}_" in name and (out / c["trajectory_csv"]).is_file()
    html = (out / "report.html").read_text()
    assert "shortest, m = 6" in html and "shortest, m = 10" in html  # trade-off legend
    assert "searched in 1.0–3.0" in html


def _numbers(doc: dict) -> list:
    return [(c["t_f_s"], c["control_points"], c["start"], c["objective"], c["af_optimal"],
             c["test_hours"], c["equal_life"], c["bound"]) for c in doc["cases"]]


@pytest.mark.slow  # an end-to-end run of ~20 s (make test-all runs it)
def test_a_search_stopped_in_its_refinement_resumes_to_the_same_cases(searched, tmp_path):
    """SIGTERM once the bisection has begun (1 worker), --resume with 2: the cases, bounds and
    recommendation of the uninterrupted 2-worker run; the killed worker's study files are
    removed too (the run's temporary folders are looked for in a TMPDIR of the test's own)."""
    import os
    import signal

    _, ref, _ = searched
    out, tmp = tmp_path / "out", tmp_path / "tmp"
    tmp.mkdir()
    env = {**os.environ, "TMPDIR": str(tmp)}
    cmd = [sys.executable, "-m", "altplan.cli", "run", STUDY, "-o", str(out), "--no-pdf"]
    run = subprocess.Popen(cmd + ["--jobs", "1"], cwd=ROOT, stderr=subprocess.PIPE, text=True,
                           env=env)
    first_round = 5 * 2 * 2  # coarse cycle times x series x objectives
    for line in run.stderr:
        if line.startswith(f"[{first_round + 1}/"):  # a bisected cycle time is done
            break
    run.send_signal(signal.SIGTERM)
    assert run.wait(timeout=10) == 128 + signal.SIGTERM
    assert not out.exists()
    assert sorted(p.name for p in tmp.glob("altplan-*")) == []
    done = subprocess.run(cmd + ["--jobs", "2", "--resume"], cwd=ROOT, capture_output=True,
                          text=True, timeout=600, env=env)
    assert done.returncode in (0, 1) and "Traceback" not in done.stderr, done.stderr[-2000:]
    assert sorted(p.name for p in tmp.glob("altplan-*")) == []
    doc = json.loads((out / "results.json").read_text())
    assert doc["provenance"]["solves_reused"] > first_round // 2
    assert _numbers(doc) == _numbers(ref)
    assert doc["recommended"] == ref["recommended"]


def test_starts_are_cases_from_seeded_motions(tmp_path):
    """motion.starts: 2 -> per cycle time a case from the uniform motion (start 0) and one from
    a seeded perturbation of it (start 1), each with its own initial trajectory and status."""
    import yaml

    data = yaml.safe_load((ROOT / "tests" / "studies" / "planar2.yaml").read_text())
    data["robot"]["urdf"] = str(ROOT / "tests" / "robots" / "planar2.urdf")
    data["motion"].update(cycle_times_s=[1], starts=2, objectives=["equalize", "shortest"])
    study = tmp_path / "starts.yaml"
    study.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "altplan.cli", "run", str(study), "-o", str(out),
                           "--no-pdf", "--jobs", "2"], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode in (0, 1) and "Traceback" not in proc.stderr, proc.stderr[-2000:]
    doc = json.loads((out / "results.json").read_text())
    assert [(c["start"], c["objective"]) for c in doc["cases"]] == [
        (0, "equalize"), (0, "shortest"), (1, "equalize"), (1, "shortest")]
    assert all(c["equal_life"] in ("found", "impossible", "not found") for c in doc["cases"])
    inits = [(out / c["initial_trajectory_csv"]).read_text() for c in doc["cases"][::2]]
    assert "_start1_" in doc["cases"][2]["initial_trajectory_csv"] and inits[0] != inits[1]
    assert doc["cases"][0]["af_initial"] != doc["cases"][2]["af_initial"]
