"""Issue 15's vendor cases with control_points left to the tool (slow: `make test-all`)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_ur5_4kg_is_found_with_both_objectives(tmp_path):
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "altplan.cli", "run",
                           str(ROOT / "tests/studies/ur5_4kg_auto.yaml"), "-o", str(out),
                           "--no-pdf", "--jobs", "1"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((out / "results.json").read_text())
    by = {c["objective"]: c for c in doc["cases"]}
    assert set(by) == {"equalize", "shortest"}
    for c in by.values():
        assert c["equal_life"] == "found" and c["feasible"] and c["T_accel_cv"] <= 5e-4
        assert c["control_points"] > 10  # m = 10 does not find it: the tool had to raise m
        assert c["control_points_tried"][0]["m"] == 10
        assert c["min_clearance_m"] >= c["clearance_required_m"] - 1e-6
    assert by["shortest"]["bound_fraction"] is not None
    # "initial" is the uniform motion of the m kept, in results.json and in its CSV alike: the
    # report's independent re-check of the recommended case agrees
    html = (out / "report.html").read_text()
    assert 'id="recheck-result">CONSISTENT<' in html
