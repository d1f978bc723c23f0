"""Report renderer: content of report.html / report.pdf against results.json.

The fixture (tests/fixtures/report/make_fixture.py) writes a self-consistent results.json and
1 ms CSVs: 2 objectives x 3 cycle times, one case not converged, one infeasible, a
recommended case, and a study name containing <script>alert(1)</script>.  The full HTML+PDF
report is rendered once per module (WeasyPrint takes seconds).
"""

from __future__ import annotations

import importlib.util
import io
import json
import re
import shutil
from collections import Counter
from html import escape as html_escape
from html.parser import HTMLParser
from pathlib import Path

import pytest

pypdf = pytest.importorskip("pypdf")

from altplan import report  # noqa: E402
from altplan.report import ReportError, fmt_days, fmt_hours, fmt_int, fmt_pct, fmt_sci, fmt_tf  # noqa: E402

_spec = importlib.util.spec_from_file_location(
    "report_fixture", Path(__file__).parent / "fixtures" / "report" / "make_fixture.py")
fixture_mod = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fixture_mod)

SCRIPT = "<script>alert(1)</script>"
VOID = {"br", "col", "meta", "img", "hr", "input", "link", "source", "wbr"}


class _Elements(HTMLParser):
    """id -> {"tag", "class", "text"} for every element with an id (text of all descendants)."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.by_id: dict[str, dict] = {}
        self.ids: list[str] = []
        self._stack: list[tuple[str, str | None]] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        el_id = a.get("id")
        if el_id is not None:
            self.ids.append(el_id)
            self.by_id[el_id] = {"tag": tag, "class": (a.get("class") or "").split(), "text": "",
                                 "attrs": a}
        if tag not in VOID:
            self._stack.append((tag, el_id))

    def handle_startendtag(self, tag, attrs):
        el_id = dict(attrs).get("id")
        if el_id is not None:
            self.ids.append(el_id)

    def handle_endtag(self, tag):
        while self._stack:
            t, _ = self._stack.pop()
            if t == tag:
                break

    def handle_data(self, data):
        for _, el_id in self._stack:
            if el_id is not None:
                self.by_id[el_id]["text"] += data


def _norm(s: str) -> str:
    """Collapse the (narrow) no-break spaces used for digit grouping and units."""
    return re.sub(r"\s+", " ", s.replace("\u202f", " ").replace("\u00a0", " ")).strip()


def _num(s: str) -> float:
    return float(_norm(s).replace(" ", "").replace("\u2212", "-").rstrip("%"))


@pytest.fixture(scope="module")
def fixture_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("run")
    fixture_mod.make_fixture(d)
    return d


@pytest.fixture(scope="module")
def rendered(fixture_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("rendered")
    shutil.copytree(fixture_dir, out, dirs_exist_ok=True)
    paths = report.write_report(out, pdf=True)
    res = json.loads((out / "results.json").read_text())
    html = (out / "report.html").read_text(encoding="utf-8")
    pdf_bytes = (out / "report.pdf").read_bytes()
    reader = pypdf.PdfReader(io.BytesIO(pdf_bytes))
    pages = [p.extract_text() or "" for p in reader.pages]
    parser = _Elements()
    parser.feed(html)
    return {"dir": out, "paths": paths, "res": res, "html": html, "pdf": pdf_bytes,
            "pages": pages, "pdf_text": _norm("\n".join(pages)), "el": parser}


def _copy(fixture_dir: Path, tmp_path: Path) -> Path:
    d = tmp_path / "run"
    shutil.copytree(fixture_dir, d)
    return d


def _edit(d: Path, fn) -> None:
    p = d / "results.json"
    res = json.loads(p.read_text())
    fn(res)
    p.write_text(json.dumps(res))


# ------------------------------------------------------------------ formatting

def test_formatters():
    assert fmt_sci(0.0452) == "4.520e-02"
    assert fmt_sci(1.2085e-3) == "1.208e-03" or fmt_sci(1.2085e-3) == "1.209e-03"
    assert fmt_pct(0.0004) == "0.04\u00a0%"
    assert fmt_pct(1.089) == "108.90\u00a0%"
    assert fmt_tf(2) == "2.0" and fmt_tf(2.25) == "2.25"
    assert _norm(fmt_hours(3120.01)) == "3120.1"          # rounded up, never short
    assert _norm(fmt_hours(3120.0)) == "3120.0"           # exact values stay
    assert _norm(fmt_hours(1234567.04)) == "1 234 567.1"
    assert _norm(fmt_int(5616000)) == "5 616 000"
    assert _norm(fmt_days(156.0)) == "156.0"
    assert fmt_sci(None) == fmt_sci(float("nan")) == "\u2014"


# ------------------------------------------------------------------ output files

def test_writes_both_files_and_no_temporaries(rendered):
    d = rendered["dir"]
    assert rendered["paths"] == [d / "report.html", d / "report.pdf"]
    assert rendered["pdf"].startswith(b"%PDF")
    assert not [p.name for p in d.iterdir() if p.name.endswith(".tmp")]


def test_pdf_is_a4_with_header_and_page_x_of_y(rendered):
    reader = pypdf.PdfReader(io.BytesIO(rendered["pdf"]))
    n = len(reader.pages)
    assert n >= 5
    w, h = (float(x) for x in reader.pages[0].mediabox[2:])
    assert abs(w - 595.3) < 1 and abs(h - 841.9) < 1          # A4 in pt
    for i, text in enumerate(rendered["pages"], start=1):
        t = _norm(text)
        assert f"Page {i} of {n}" in t
        assert "Accelerated life test plan" in t
        assert SCRIPT in t  # the study name is the running header, as plain text


# ------------------------------------------------------------------ summary

def test_pdf_summary_shows_recommended_values_as_printed(rendered):
    res, text = rendered["res"], rendered["pdf_text"]
    c = res["cases"][res["recommended"]["index"]]
    tf, af, hours = fmt_tf(c["t_f_s"]), fmt_sci(c["af_mean"]), _norm(fmt_hours(c["test_hours"]))
    cycles, days = _norm(fmt_int(c["cycles"])), _norm(fmt_days(c["calendar_days"]))
    assert float(tf) == res["recommended"]["t_f_s"]
    assert abs(float(af) / c["af_mean"] - 1) < 5e-4
    assert 0 <= _num(hours) - c["test_hours"] < 0.1 + 1e-9
    assert _num(cycles) == c["cycles"]
    sentence = (f"Run test mode tf = {tf} s ({c['objective']}) for {hours} h ({cycles} cycles, "
                f"{days} days at 20 h/day")
    assert sentence in text
    for s in (f"= {tf} s", af, f"{hours} h", f"{cycles} cycles", f"{days} days"):
        assert s in text, s


def test_html_summary_cells(rendered):
    res, el = rendered["res"], rendered["el"].by_id
    c = res["cases"][res["recommended"]["index"]]
    assert el["sum-tf"]["text"] == fmt_tf(c["t_f_s"])
    assert el["sum-objective"]["text"] == c["objective"]
    assert el["sum-af"]["text"] == fmt_sci(c["af_mean"])
    assert el["sum-hours"]["text"] == fmt_hours(c["test_hours"])
    assert el["sum-cycles"]["text"] == fmt_int(c["cycles"])
    assert el["sum-days"]["text"] == fmt_days(c["calendar_days"])
    sentence = _norm(el["manager-sentence"]["text"])
    assert sentence.startswith(f"Run test mode tf = {fmt_tf(c['t_f_s'])} s ({c['objective']}) for "
                               f"{_norm(fmt_hours(c['test_hours']))} h")
    assert "on 1 robot to demonstrate B10 = 6000 h at 90 % confidence for all six gearboxes." \
        in sentence


# ------------------------------------------------------------------ tables

def test_html_af_table_cells_equal_results(rendered):
    res, el = rendered["res"], rendered["el"].by_id
    n = 0
    for i, c in enumerate(res["cases"]):
        for key, tag in (("af_initial", "ini"), ("af_optimal", "opt")):
            for j, v in enumerate(c[key], start=1):
                cell = el[f"af-c{i}-{tag}-j{j}"]
                assert cell["tag"] == "td" and "af" in cell["class"]
                assert cell["text"] == fmt_sci(v)
                assert re.fullmatch(r"\d\.\d{3}e[+-]\d\d", cell["text"])
                assert abs(float(cell["text"]) - v) <= 5.001e-4 * abs(v)
                n += 1
        for tag, pre in (("ini", "af_initial_"), ("opt", "af_")):
            assert el[f"stat-c{i}-{tag}-mean"]["text"] == fmt_sci(c[pre + "mean"])
            assert el[f"stat-c{i}-{tag}-std"]["text"] == fmt_sci(c[pre + "std"])
            cv = el[f"stat-c{i}-{tag}-cv"]["text"]
            assert re.fullmatch(r"\d+\.\d\d\u00a0%", cv)
            assert abs(_num(cv) - 100 * c[pre + "cv"]) <= 0.005 + 1e-9
    assert n == 2 * 6 * len(res["cases"])


def test_study_name_and_free_text_escaped(rendered):
    html = rendered["html"]
    assert SCRIPT not in html
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert "<script" not in html.lower()
    assert "<b>(bold?)</b>" not in html and "&lt;b&gt;(bold?)&lt;/b&gt;" in html
    assert "<i>assumption</i>" not in html and "&lt;i&gt;assumption&lt;/i&gt;" in html
    assert rendered["el"].by_id["study-name"]["text"] == rendered["res"]["study"]


def test_bad_cases_marked_and_not_recommended(rendered):
    res, el = rendered["res"], rendered["el"].by_id
    rec = res["recommended"]["index"]
    nc = [i for i, c in enumerate(res["cases"]) if not c["converged"]]
    inf = [i for i, c in enumerate(res["cases"]) if not c["feasible"]]
    assert nc and inf and rec not in nc + inf
    for i in nc:
        row = el[f"case-{i}"]
        assert {"status-notconverged", "bad"} <= set(row["class"])
        assert "NOT CONVERGED" in row["text"] and "recommended" not in row["class"]
        assert "NOT CONVERGED" in el[f"af-row-c{i}-ini"]["text"]
        assert "bad" in el[f"af-row-c{i}-opt"]["class"]
        assert res["cases"][i]["message"] in rendered["html"]
    for i in inf:
        row = el[f"case-{i}"]
        assert {"status-infeasible", "bad"} <= set(row["class"])
        assert "INFEASIBLE" in row["text"] and "recommended" not in row["class"]
        assert "INFEASIBLE" in el[f"limits-case-{i}"]["text"]
        for v in res["cases"][i]["violations"]:
            assert html_escape(v, quote=False) in rendered["html"]
    assert "recommended" in el[f"case-{rec}"]["class"]
    assert "bad" not in el[f"case-{rec}"]["class"]
    assert sum("recommended" in e["class"] for k, e in el.items() if k.startswith("case-")) == 1
    assert "NOT CONVERGED" in rendered["pdf_text"] and "INFEASIBLE" in rendered["pdf_text"]


def test_limit_table_flags_violated_cells(rendered):
    html = rendered["html"]
    # the infeasible fixture case has J5 at 100.4 % of tau_max: a red cell with a marker
    assert re.search(r'<td class="num viol">100\.40</td>', html)
    assert "VIOLATED: torque" in html and "VIOLATED: torque rate" in html


def test_recheck_against_csv_is_consistent(rendered):
    assert rendered["el"].by_id["recheck-result"]["text"] == "CONSISTENT"
    assert "MISMATCH" not in rendered["el"].by_id["recheck-table"]["text"]


def test_sample_size_table(rendered):
    res, text = rendered["res"], _norm(rendered["el"].by_id["sample-size-table"]["text"])
    for r in res["sample_size_tradeoff"]:
        for s in (fmt_hours(r["test_hours"]), fmt_int(r["cycles"]), fmt_days(r["calendar_days"])):
            assert _norm(s) in text


def test_figures_are_inline_svg_and_self_contained(rendered):
    html, el = rendered["html"], rendered["el"]
    assert html.count("<svg") == 5  # trade-off, convergence, angle/speed/torque
    for fid in ("fig-tradeoff", "fig-convergence", "fig-motion-angle", "fig-motion-speed",
                "fig-motion-torque"):
        assert fid in el.by_id
    assert "<img" not in html and "<link" not in html and "@import" not in html
    assert not re.search(r'(src|href)="(?!#)', html)  # no external references at all
    dup = [k for k, n in Counter(el.ids).items() if n > 1]
    assert not dup, dup[:5]


def test_signoff_and_provenance(rendered):
    el = rendered["el"].by_id
    text = _norm(rendered["html"])
    for role in ("Prepared", "Reviewed", "Approved"):
        assert f'<th class="role">{role}</th>' in rendered["html"]
    prov = _norm(el["provenance-table"]["text"])
    p = rendered["res"]["provenance"]
    for v in (p["git_commit"], p["study_sha256"], p["robot_sha256"], p["versions"]["drake"],
              p["run_date"]):
        assert v in prov
    # the machine and its kernels as such, not as versions of a package
    assert f"Numerical kernels{p['versions']['kernels']}" in prov  # cells join unspaced
    assert "kernels version" not in prov and "cpu version" not in prov
    assert "Sign-off" in text


# ------------------------------------------------------------------ failures

def test_pdf_renderer_loads_nothing_external():
    with pytest.raises(ReportError, match="self-contained"):
        report.render_pdf('<p>x</p><img src="file:///etc/hostname">')


def test_missing_csv_raises_and_leaves_nothing(fixture_dir, tmp_path):
    d = _copy(fixture_dir, tmp_path)
    res = json.loads((d / "results.json").read_text())
    rel = res["cases"][res["recommended"]["index"]]["trajectory_csv"]
    (d / rel).unlink()
    with pytest.raises(ReportError, match=re.escape(rel)):
        report.write_report(d)
    left = {p.name for p in d.iterdir()}
    assert not {"report.html", "report.pdf"} & left
    assert not [n for n in left if n.endswith(".tmp")]


def test_pdf_failure_leaves_no_html(fixture_dir, tmp_path, monkeypatch):
    d = _copy(fixture_dir, tmp_path)
    _edit(d, lambda r: r.update(recommended=None, sample_size_tradeoff=[]))  # fast: 1 figure

    def boom(html):
        raise RuntimeError("weasyprint exploded")

    monkeypatch.setattr(report.render, "render_pdf", boom)
    with pytest.raises(RuntimeError, match="exploded"):
        report.write_report(d, pdf=True)
    assert sorted(p.name for p in d.iterdir()) == ["results.json", "trajectories"]


def test_rule_recheck_flags_a_suboptimal_recommendation(fixture_dir, monkeypatch):
    for name in ("fig_tradeoff", "fig_convergence", "fig_motion"):  # figures are not the point
        monkeypatch.setattr(report.view, name, lambda *a, **k: "<svg></svg>")
    res = report.load_results(fixture_dir)
    rec = res["recommended"]["index"]
    assert report.recommendable(res["cases"]) == {rec}
    assert report.build_view(res, fixture_dir)["warnings"] == []
    other = next(i for i, c in enumerate(res["cases"])
                 if i != rec and c["converged"] and c["feasible"])
    res["recommended"] = {"t_f_s": res["cases"][other]["t_f_s"],
                          "objective": res["cases"][other]["objective"], "index": other}
    warnings = report.build_view(res, fixture_dir)["warnings"]
    assert any(f"selects Case {rec + 1}, but results.json recommends Case {other + 1}" in w
               for w in warnings)


def test_recommending_an_infeasible_case_is_refused(fixture_dir, tmp_path):
    d = _copy(fixture_dir, tmp_path)
    res = json.loads((d / "results.json").read_text())
    bad = next(i for i, c in enumerate(res["cases"]) if not c["feasible"])
    _edit(d, lambda r: r.update(recommended={"t_f_s": r["cases"][bad]["t_f_s"],
                                             "objective": r["cases"][bad]["objective"],
                                             "index": bad}))
    with pytest.raises(ReportError, match="equal life was not found"):
        report.write_report(d, pdf=False)
    assert not (d / "report.html").exists()


def test_malformed_results_named_in_error(fixture_dir, tmp_path):
    d = _copy(fixture_dir, tmp_path)
    _edit(d, lambda r: r["cases"][2]["af_optimal"].pop())
    with pytest.raises(ReportError, match=r"cases\[2\]\.af_optimal"):
        report.write_report(d, pdf=False)
    (d / "results.json").unlink()
    with pytest.raises(ReportError, match="results.json: not found"):
        report.write_report(d, pdf=False)


def test_no_recommendation_says_so_in_red_via_cli(fixture_dir, tmp_path, capsys):
    d = _copy(fixture_dir, tmp_path)

    def fail_all(r):
        r["recommended"] = None
        r["sample_size_tradeoff"] = []
        for c in r["cases"]:
            c["feasible"] = False
    _edit(d, fail_all)
    assert report.main([str(d), "--no-pdf"]) == 0
    assert capsys.readouterr().out.strip() == str(d / "report.html")
    p = _Elements()
    p.feed((d / "report.html").read_text())
    box = p.by_id["no-recommendation"]
    assert "alert" in box["class"]
    assert "no case reached equal life within every limit" in box["text"]
    assert "no test can be recommended" in box["text"]
    assert "sum-hours" not in p.by_id and not (d / "report.pdf").exists()
    # and the CLI reports errors without a traceback
    (d / "results.json").unlink()
    assert report.main([str(d)]) == 1
    assert "results.json: not found" in capsys.readouterr().err


def test_figure_5_1_caption_counts_what_it_plots(rendered):
    """The convergence figure plots the kept route's history; its caption gives that count,
    and the case's total over every route separately (they differ whenever several routes or
    rounds ran)."""
    res = rendered["res"]
    rec = res["cases"][res["recommended"]["index"]]
    n = len(rec["history"]["objective"])
    cap = _norm(re.search(r"<b>Figure 5.1</b>(.*?)</figcaption>", rendered["html"], re.S)[1])
    assert f"): {n} iterates," in cap, cap
    assert f"took {rec['iterations']} iterations" in cap, cap


def test_recheck_covers_the_list_of_limits_and_catches_a_wrong_average(fixture_dir):
    """Table 7.2 re-computes every shown limit of motion.limits it can from the CSV (averages
    included); an average torque in results.json 2 % off the CSV's is a MISMATCH."""
    from altplan.report.load import load_trajectory
    from altplan.report.recheck import recheck_case, recheck_columns
    from motion.limits import JOINT_LIMITS

    assert {c["key"] for c in recheck_columns()} == {
        lim.key for lim in JOINT_LIMITS if lim.shown}
    res = json.loads((fixture_dir / "results.json").read_text())
    joints = res["inputs"]["joints"]
    case = res["cases"][res["recommended"]["index"]]
    opt = load_trajectory(fixture_dir / case["trajectory_csv"], len(joints))
    assert recheck_case(case, opt, None, joints)["ok"]
    from altplan.report.recheck import limit_peaks
    teq = limit_peaks(opt, joints)["avg_torque"].tolist()  # the synthetic fixture has none
    assert recheck_case(dict(case, avg_torque_Nm=teq), opt, None, joints)["ok"]
    case = dict(case, avg_torque_Nm=teq)
    wrong = dict(case, avg_torque_Nm=[1.02 * v for v in teq])
    out = recheck_case(wrong, opt, None, joints)
    moving = [r for r, v in zip(out["rows"], case["avg_torque_Nm"]) if v > 0]
    assert not out["ok"] and moving and not any(r["ok"] for r in moving)


def test_a_text_row_the_same_for_every_joint_is_one_cell(fixture_dir, tmp_path):
    """The datasheet a robot's limits come from, named once across the joints; a row that
    differs by joint keeps one cell per joint."""
    d = _copy(fixture_dir, tmp_path)
    source = "UR5 technical specifications (CB3): joint speed 180 deg/s"

    def edit(res):
        for i, jt in enumerate(res["inputs"]["joints"]):
            jt["limits_source"] = source
            jt["gearbox_source"] = f"catalogue page {i}"
    _edit(d, edit)
    report.write_report(d, pdf=False)
    html = (d / "report.html").read_text(encoding="utf-8")
    n = len(json.loads((d / "results.json").read_text())["inputs"]["joints"])
    assert html.count(source) == 1, html.count(source)
    assert f'colspan="{n}">{source} (every joint)</td>' in html
    for i in range(n):
        assert html.count(f"catalogue page {i}<") == 1
