PY := .venv/bin/python
STAMP := .venv/.installed

.PHONY: install test test-all report bench clean

install: $(STAMP)

$(STAMP): pyproject.toml
	python3 -m venv .venv
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

test: install
	$(PY) -m pytest -m "not slow"

test-all: install
	$(PY) -m pytest

report: install
	.venv/bin/altplan run studies/yoo2020.yaml -o reports/yoo2020 --objective both

bench: install
	$(PY) benchmarks/bench_paper.py

clean:
	rm -rf .venv reports
