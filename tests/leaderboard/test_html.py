"""``leaderboard/index.html`` in a real headless browser: it loads offline, shows every entry,
and sorting works."""

from __future__ import annotations

import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import pytest

from sdrl_bench.leaderboard import submit
from sdrl_bench.leaderboard.render import COLUMNS
from tests.leaderboard.fixtures import official_doc, write

BROWSER = next(
    (shutil.which(b) for b in ("chromium", "chromium-browser", "google-chrome") if shutil.which(b)),
    None,
)
pytestmark = pytest.mark.skipif(
    BROWSER is None, reason="no headless Chromium (.ci/run installs Debian's chromium)"
)


class _Cells(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.rows: list[list[str]] = []
        self._cell: list[str] | None = None
        self._in_body = False
        self.external: list[str] = []

    def handle_starttag(self, tag, attrs):  # type: ignore[no-untyped-def]
        attrs = dict(attrs)
        for key in ("src", "href"):
            if attrs.get(key, "").startswith(("http:", "https:", "//")):
                self.external.append(attrs[key])
        if tag == "tbody":
            self._in_body = True
        elif tag == "tr" and self._in_body:
            self.rows.append([])
        elif tag == "td" and self._in_body:
            self._cell = []

    def handle_endtag(self, tag):  # type: ignore[no-untyped-def]
        if tag == "tbody":
            self._in_body = False
        elif tag == "td" and self._cell is not None:
            self.rows[-1].append("".join(self._cell))
            self._cell = None

    def handle_data(self, data):  # type: ignore[no-untyped-def]
        if self._cell is not None:
            self._cell.append(data)


def dump_dom(page: Path, fragment: str, tmp_path: Path) -> str:
    cmd = [
        BROWSER,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--dump-dom",
        f"file://{page}{fragment}",
    ]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=True)
    return out.stdout


@pytest.fixture(scope="module")
def page(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("html")
    board = tmp / "board"
    for algo, every in (("tqc", 2), ("tqc_sd", 3), ("tqc_lag", 5)):
        write(tmp / f"{algo}.json", official_doc(algo=algo, success_every=every))
        submit(tmp / f"{algo}.json", board, "alice")
    return board / "index.html"


def test_page_loads_offline_and_shows_every_entry(page, tmp_path):
    dom = dump_dom(page, "", tmp_path)
    parser = _Cells()
    parser.feed(dom)
    assert not parser.external, parser.external
    algos = [row[1] for row in parser.rows]
    assert sorted(algos) == ["tqc", "tqc_lag", "tqc_sd"]
    assert algos[0] == "tqc"  # ranked by safe success (1/2 of seeds' episodes succeed)


def test_sorting_reorders_rows_in_the_browser(page, tmp_path):
    col = [name for name, _ in COLUMNS].index("safe_success")
    parser = _Cells()
    parser.feed(dump_dom(page, f"#sort={col}:asc", tmp_path))
    values = [float(re.match(r"[\d.]+", row[col]).group()) for row in parser.rows]
    assert values == sorted(values) and values[0] < values[-1]
    parser = _Cells()
    parser.feed(dump_dom(page, "#sort=1", tmp_path))  # by algo name, descending
    assert [row[1] for row in parser.rows] == ["tqc_sd", "tqc_lag", "tqc"]
