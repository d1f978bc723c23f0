PY := .venv/bin/python
STAMP := .venv/.installed
JOBS ?= $(shell nproc 2>/dev/null || echo 2)

.PHONY: install test test-all report bench clean

install: $(STAMP)

# setuptools warns on every editable install of a flat layout (BuildBackendWarning, a
# UserWarning); nothing to act on, so it is kept out of the output
$(STAMP): pyproject.toml
	python3 -m venv .venv
	$(PY) -m pip install -q --upgrade pip
	PYTHONWARNINGS=ignore::UserWarning $(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

# one test process per core (pytest-xdist); the tests that share a session's run are kept in
# one process (tests/conftest.py), so no run is made twice
test: install
	$(PY) -m pytest -m "not slow" -n $(JOBS) --dist loadgroup --durations=15

test-all: install
	$(PY) -m pytest --durations=15

report: install
	.venv/bin/altplan run studies/yoo2020.yaml -o reports/yoo2020 --objective both --jobs $(JOBS)

# Every figure of docs/benchmarks.md, each appended under its commit, date and core count
# (benchmarks/record.py). Hours on 2 cores: the robustness runs alone take most of them.
BENCH_OUT ?= docs/benchmarks.md
bench: install
	$(PY) benchmarks/bench_paper.py --jobs $(JOBS) --out $(BENCH_OUT)
	$(PY) benchmarks/bench_solvers.py --out $(BENCH_OUT)
	$(PY) benchmarks/bench_collision.py --out $(BENCH_OUT)
	$(PY) benchmarks/bench_parallel.py --out $(BENCH_OUT)
	$(PY) benchmarks/bench_rows.py --out $(BENCH_OUT)
	$(PY) benchmarks/bench_joint_m.py --out $(BENCH_OUT)
	$(PY) benchmarks/bench_issue_cases.py --jobs $(JOBS) --out $(BENCH_OUT)
	$(PY) benchmarks/bench_robustness.py --seed 1 --cases 40 --jobs $(JOBS) --out $(BENCH_OUT)
	$(PY) benchmarks/bench_robustness.py --seed 2 --cases 40 --jobs $(JOBS) --out $(BENCH_OUT)

clean:
	rm -rf .venv reports
