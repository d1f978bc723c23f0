"""Report part: rendering (Jinja2, WeasyPrint) and writing report.html / report.pdf atomically."""

from __future__ import annotations

import argparse
import base64
import logging
import os
import sys
import tempfile
from pathlib import Path

import jinja2

from .load import ReportError, load_results
from .view import build_view



TEMPLATE_DIR = Path(__file__).resolve().parents[2] / "templates"
TEMPLATE_NAME = "report.html.j2"


def _svg_data_uri(svg: str) -> str:
    return "data:image/svg+xml;base64," + base64.b64encode(svg.encode("utf-8")).decode("ascii")


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATE_DIR)),
                             autoescape=True, undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True)
    env.filters["svg_data_uri"] = _svg_data_uri
    return env


def render_html(view: dict, *, svg_as_img: bool = False) -> str:
    """The report as one self-contained HTML string.

    Figures are inline ``<svg>`` elements; with ``svg_as_img`` the same SVG goes into
    ``<img src="data:image/svg+xml;base64,…">`` instead, which WeasyPrint lays out ~25 %
    faster (it then does not cascade the page's CSS over thousands of SVG elements).
    """
    return _environment().get_template(TEMPLATE_NAME).render(**view, svg_as_img=svg_as_img)


def _data_only_fetcher():
    """The report is self-contained: WeasyPrint may decode data: URIs and load nothing else
    (no files, no network); anything else stops the rendering."""
    try:
        from weasyprint.urls import URLFetcher  # WeasyPrint >= 70
    except ImportError:  # older WeasyPrint: fetchers are plain functions
        from weasyprint import default_url_fetcher

        def fetch(url, *args, **kwargs):
            if not url.startswith("data:"):
                raise ReportError(f"report tried to load an external resource: {url[:80]}")
            return default_url_fetcher(url, *args, **kwargs)
        return fetch
    return URLFetcher(allowed_protocols=("data",), fail_on_errors=True)


def render_pdf(html: str) -> bytes:
    from weasyprint import HTML  # heavy import: only when a PDF is wanted
    try:
        from weasyprint.urls import FatalURLFetchingError  # WeasyPrint >= 70
    except ImportError:
        FatalURLFetchingError = ReportError  # older: our fetcher raises ReportError itself
    # WeasyPrint warns about its font subsetter on every run; Drake's parser may have given the
    # root logger a stderr handler (a URDF with tags it ignores), which would print them
    log = logging.getLogger("weasyprint")
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        return HTML(string=html, base_url=None, url_fetcher=_data_only_fetcher()).write_pdf()
    except FatalURLFetchingError as e:
        raise ReportError(f"the report must be self-contained: {e}") from None
    finally:
        log.setLevel(level)


def _atomic_write(files: dict[Path, bytes]) -> None:
    """Write every file to a temp file next to it, then os.replace them all; on any error
    remove the temp files so that nothing half-written is left behind."""
    temps: list[tuple[str, Path]] = []
    try:
        for dest, data in files.items():
            fd, tmp = tempfile.mkstemp(dir=dest.parent, prefix=f".{dest.name}.", suffix=".tmp")
            temps.append((tmp, dest))
            with os.fdopen(fd, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
            os.chmod(tmp, 0o644)
        for tmp, dest in temps:
            os.replace(tmp, dest)
    finally:
        for tmp, _ in temps:
            if os.path.exists(tmp):
                os.unlink(tmp)


def write_report(outdir: Path, *, pdf: bool = True) -> list[Path]:
    """Render ``outdir/results.json`` to ``report.html`` (+ ``report.pdf``); returns the paths.

    Raises ReportError on bad input; nothing is written unless everything rendered.
    """
    outdir = Path(outdir)
    res = load_results(outdir)
    view = build_view(res, outdir)
    files = {outdir / "report.html": render_html(view).encode("utf-8")}
    if pdf:
        files[outdir / "report.pdf"] = render_pdf(render_html(view, svg_as_img=True))
    _atomic_write(files)
    return list(files)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m altplan.report",
                                 description="Render OUTDIR/results.json to report.html/.pdf")
    ap.add_argument("outdir", type=Path)
    ap.add_argument("--no-pdf", action="store_true", help="write report.html only")
    a = ap.parse_args(argv)
    try:
        paths = write_report(a.outdir, pdf=not a.no_pdf)
    except ReportError as e:
        print(f"altplan.report: error: {e}", file=sys.stderr)
        return 1
    for p in paths:
        print(p)
    return 0

