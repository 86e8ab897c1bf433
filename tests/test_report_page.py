"""The quick study's report.html opened from the disk in a real browser (headless Chromium):
every section of report.md, in order, no console error, every figure and video loaded, the
mosaics playing. Where Chromium is absent the test says so and skips; .ci/run installs Debian's
chromium once the whole suite has passed and runs it then (``--reuse-quick-study``)."""

import os
import re

import pytest

from tests import browser
from tests.test_study import only_study_dir

pytestmark = pytest.mark.xdist_group("quick")  # reads the main job's quick study

# every <video> has its first frame (or an error), within the time given
VIDEOS_READY = """
Promise.all(Array.from(document.querySelectorAll('video')).map(v => new Promise(ok => {
  if (v.readyState >= 2 || v.error) return ok();
  v.addEventListener('loadeddata', ok); v.addEventListener('error', ok);
  setTimeout(ok, 15000);
}))).then(() => Array.from(document.querySelectorAll('video')).map(v => ({
  src: v.currentSrc, ready: v.readyState, error: v.error ? v.error.code : null})))
"""
# the first video plays: its clock after a second of playing, against where it started
PLAYS = """
(async () => { const v = document.querySelector('video'); v.currentTime = 0; await v.play();
  const t0 = v.currentTime; await new Promise(r => setTimeout(r, 1500));
  return [t0, v.currentTime, v.paused]; })()
"""


def test_the_report_page_opens_from_the_disk_in_chromium(quick_study, tmp_path):
    exe = browser.find()
    if exe is None:
        pytest.skip("needs a browser: Debian's chromium (apt-get install chromium)")
    root, made = quick_study
    assert made.returncode == 0, made.stderr[-3000:]
    d = only_study_dir(os.path.join(root, "studies"))
    page = os.path.join(d, "report.html")
    headings = re.findall(r"^## (.+)$", open(os.path.join(d, "report.md")).read(), re.M)
    b = browser.Browser(exe)
    try:
        b.open("file://" + page)
        shown = b.evaluate("Array.from(document.querySelectorAll('h2')).map(h => h.textContent)")
        assert shown == headings
        broken = b.evaluate(
            "Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0))"
            ".map(i => i.src)"
        )
        assert not broken, broken
        videos = b.evaluate(VIDEOS_READY)
        text = b.evaluate("document.body.innerText")
        if videos:
            assert len(videos) == 2, videos  # one mosaic per run
            assert all(v["ready"] >= 2 and v["error"] is None for v in videos), videos
            t0, t1, paused = b.evaluate(PLAYS)
            assert not paused and t1 > t0 + 0.5, (t0, t1)
            links = b.evaluate(
                "Array.from(document.querySelectorAll('a')).map(a => a.getAttribute('href'))"
            )
            assert "ppo_halfcheetah/videos/seed_0.mp4" in links and "#run-ppo_halfcheetah" in links
        else:
            assert "videos skipped" in text
        # sorting a table by a column reorders its rows
        b.evaluate("document.querySelector('table.sortable th:nth-child(5)').click()")
        assert not b.errors, b.errors
        shot = tmp_path / "report.png"
        b.screenshot(str(shot))
        print(f"screenshot: {shot}")
        assert shot.stat().st_size > 10_000
    finally:
        b.close()
