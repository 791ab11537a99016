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
        self._ranking = True
        self.external: list[str] = []

    def handle_starttag(self, tag, attrs):  # type: ignore[no-untyped-def]
        attrs = dict(attrs)
        # Resources the page loads (a link to another page loads nothing).
        for key in ("src", "href") if tag != "a" else ():
            if attrs.get(key, "").startswith(("http:", "https:", "//")):
                self.external.append(attrs[key])
        if tag == "table":  # the rankings, not the static tables (claim, robustness, grid)
            self._ranking = "static" not in attrs.get("class", "").split()
        if tag == "tbody":
            self._in_body = self._ranking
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


def _browser_args(tmp_path: Path) -> list[str]:
    """Headless Chromium, offline, in a 1400 x 1000 window."""
    return [
        BROWSER,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--window-size=1400,1000",
        f"--user-data-dir={tmp_path / 'profile'}",
    ]


def dump_dom(page: Path, fragment: str, tmp_path: Path) -> str:
    cmd = [*_browser_args(tmp_path), "--dump-dom", f"file://{page}{fragment}"]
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


MEASURE = """<script>
window.addEventListener('load', () => {
  document.body.dataset.scrollWidth = document.documentElement.scrollWidth;
  document.body.dataset.clientWidth = document.documentElement.clientWidth;
});
</script>"""


def test_page_fits_1400_px_without_horizontal_scrolling(page, tmp_path):
    measured = tmp_path / "measured.html"
    measured.write_text(page.read_text().replace("</body>", MEASURE + "</body>"))
    dom = dump_dom(measured, "", tmp_path)
    scroll = int(re.search(r'data-scroll-width="(\d+)"', dom).group(1))
    client = int(re.search(r'data-client-width="(\d+)"', dom).group(1))
    assert 0 < scroll <= client <= 1400, (scroll, client)
    shot = tmp_path / "leaderboard-1400.png"  # the test artefact
    subprocess.run(
        [*_browser_args(tmp_path), f"--screenshot={shot}", f"file://{page}"],
        capture_output=True,
        timeout=120,
        check=True,
    )
    assert shot.stat().st_size > 10_000


def test_page_has_a_pareto_plot_per_task_and_the_links(page):
    text = page.read_text()
    assert text.count('<svg class="pareto"') == 1  # one task in this board
    assert text.count("<circle") == 3  # one point per entry
    assert 'href="SUBMITTING.md"' in text and 'href="../tasks/grasp.md"' in text
    assert "Official entries follow the default protocol" in text
    assert '<th title="Safety-driven success rate' in text  # glossary tooltips


TABLE_WIDTHS = """<script>
window.addEventListener('load', () => {
  const wide = [...document.querySelectorAll('table')]
    .filter(t => t.getBoundingClientRect().right > 1400 || t.scrollWidth > t.clientWidth + 1)
    .map(t => t.id + ':' + Math.round(t.getBoundingClientRect().right));
  document.body.dataset.wideTables = wide.join(',') || 'none';
  document.body.dataset.tables = document.querySelectorAll('table').length;
});
</script>"""


def test_the_real_boards_page_keeps_every_table_of_every_task_within_1400_px(tmp_path):
    board = Path(__file__).resolve().parents[2] / "leaderboard"
    measured = tmp_path / "board.html"
    measured.write_text(
        (board / "index.html").read_text().replace("</body>", TABLE_WIDTHS + "</body>")
    )
    dom = dump_dom(measured, "", tmp_path)
    tables = int(re.search(r'data-tables="(\d+)"', dom).group(1))
    wide = re.search(r'data-wide-tables="([^"]*)"', dom).group(1)
    assert tables >= 6 and wide == "none", wide
