"""Fixtures for the results tests (the fake-run builders are fixtures of tests/conftest.py)."""
import json
import re
import shutil
import subprocess

import pytest

from rocklab.results.store import write_run


@pytest.fixture
def run_record(make_run):
    return make_run()


@pytest.fixture
def run_file(tmp_path, run_record):
    path = tmp_path / "run.h5"
    write_run(path, run_record)
    return path


# ---- the report in a real browser ------------------------------------------------------------

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

# injected first into <head>: collects uncaught errors and console.error calls, then (after
# load) measures every top-level inline SVG and writes the result into the DOM for --dump-dom
_PROBE = """<script>
window.__errs = [];
window.addEventListener('error', function (e) { window.__errs.push('error: ' + e.message); });
window.addEventListener('unhandledrejection', function (e) { window.__errs.push('rejection'); });
(function () { var ce = console.error; console.error = function () {
  window.__errs.push('console: ' + Array.prototype.join.call(arguments, ' '));
  return ce.apply(console, arguments); }; })();
window.addEventListener('load', function () {
  var out = [];
  document.querySelectorAll('figure > svg').forEach(function (s) {
    var r = s.getBoundingClientRect();
    out.push({w: r.width, h: r.height,
              n: s.querySelectorAll('path, line, polyline, polygon, rect, circle, image, text, use').length});
  });
  var pre = document.createElement('pre');
  pre.id = 'rocklab-probe';
  pre.textContent = JSON.stringify({errors: window.__errs, svgs: out});
  document.body.appendChild(pre);
});
</script>"""

_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
          "--disable-component-update", "--disable-sync", "--no-first-run",
          "--disable-dev-shm-usage"]


def _chromium(args, tmp_path, timeout=120):
    profile = tmp_path / f"profile{len(list(tmp_path.glob('profile*')))}"
    return subprocess.run([CHROMIUM, *_FLAGS, f"--user-data-dir={profile}", *args],
                          capture_output=True, text=True, timeout=timeout)


class _Browser:
    """Headless chromium on a report page: :meth:`probe` loads it with :data:`_PROBE` injected
    and returns (the probe's record: uncaught errors and each figure's size and drawing
    elements, chromium's stderr); :meth:`pdf` prints it and returns the PDF's bytes."""

    def __init__(self, tmp_path):
        self.tmp_path = tmp_path

    def probe(self, page):
        import html as _html

        probed = self.tmp_path / f"probed_{page.stem}.html"
        probed.write_text(page.read_text(encoding="utf-8").replace("<head>", "<head>" + _PROBE, 1),
                          encoding="utf-8")
        res = _chromium(["--enable-logging=stderr", "--v=0", "--virtual-time-budget=10000",
                         "--dump-dom", probed.as_uri()], self.tmp_path)
        assert res.returncode == 0, res.stderr[-2000:]
        m = re.search(r'<pre id="rocklab-probe">(.*?)</pre>', res.stdout, re.S)
        assert m, "the probe did not run: " + res.stdout[-500:] + res.stderr[-1500:]
        return json.loads(_html.unescape(m.group(1))), res.stderr

    def pdf(self, page) -> bytes:
        pdf = self.tmp_path / f"{page.stem}.pdf"
        res = _chromium(["--no-pdf-header-footer", f"--print-to-pdf={pdf}", page.as_uri()],
                        self.tmp_path)
        assert pdf.is_file(), res.stderr[-2000:]
        return pdf.read_bytes()


@pytest.fixture
def browser(tmp_path):
    """:class:`_Browser`; the test is skipped where chromium is not installed."""
    if CHROMIUM is None:
        pytest.skip("chromium not installed (bash .ci/install_browser.sh)")
    return _Browser(tmp_path)
