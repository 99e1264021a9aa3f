"""Remake the report screenshots in docs/figures/ from real runs (needs Chromium, chromedriver,
selenium and the report extra).

    python tools/regen/report_figures.py

Runs, in a temporary folder (so the pages name relative files only)::

    cogarch run paper-6 --steps 3000 --trace-file run.jsonl --out run.json --quiet
    cogarch report run.jsonl --record run.json --out run.html      # scrubber moved to step 2112
    cogarch compare paper-6 --agents ml,falcon --seeds 2 --steps 2000 --out cmp
    cogarch report cmp --out cmp.html
    cogarch graph draw knowledge/paper-18.json docs/figures/graph-paper-18.png

and saves the two pages as docs/figures/report-run.png and report-compare.png, halved in size
(2x2 box filter) to keep the repository small.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
FIGURES = ROOT / "docs" / "figures"


def cogarch(*args: str, cwd: Path) -> None:
    subprocess.run([sys.executable, "-m", "cogarch", *args], cwd=cwd, check=True)


def shoot(page: Path, out: Path, *, step: int | None = None, height: int | None = None) -> None:
    """A screenshot of ``page`` (the scrubber at ``step``), halved, as PNG."""
    import matplotlib.image as mpimg
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium") or "chromium"
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                "--window-size=1280,1000"):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver") or "chromedriver"),
                              options=options)
    try:
        driver.get(page.resolve().as_uri())
        while not driver.execute_script("return document.body.dataset.ready"):
            time.sleep(0.05)
        if step is not None:
            driver.execute_script(
                "var s = document.getElementById('scrubber'); s.value = arguments[0];"
                "s.dispatchEvent(new Event('input'));", step)
        full = driver.execute_script("return document.documentElement.scrollHeight")
        # the window's own bars take part of its height: add them, so the page fits whole
        bars = driver.execute_script("return window.outerHeight - window.innerHeight")
        driver.set_window_size(1280, min(full, height or full) + bars)
        time.sleep(0.5)  # plotly redraws on resize
        raw = out.with_suffix(".raw.png")
        driver.save_screenshot(str(raw))
    finally:
        driver.quit()
    img = mpimg.imread(raw)[..., :3]
    raw.unlink()
    h, w = img.shape[0] // 2 * 2, img.shape[1] // 2 * 2
    small = img[:h, :w].reshape(h // 2, 2, w // 2, 2, 3).mean(axis=(1, 3))
    mpimg.imsave(out, np.clip(small, 0, 1))


def main() -> int:
    FIGURES.mkdir(parents=True, exist_ok=True)
    env_root = str(ROOT)
    os.environ["PYTHONPATH"] = env_root + os.pathsep + os.environ.get("PYTHONPATH", "")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        cogarch("run", "paper-6", "--steps", "3000", "--trace-file", "run.jsonl", "--out",
                "run.json", "--quiet", cwd=work)
        cogarch("report", "run.jsonl", "--record", "run.json", "--out", "run.html", cwd=work)
        cogarch("compare", "paper-6", "--agents", "ml,falcon", "--seeds", "2", "--steps", "2000",
                "--out", "cmp", cwd=work)
        cogarch("report", "cmp", "--out", "cmp.html", cwd=work)
        shoot(work / "run.html", FIGURES / "report-run.png", step=2112, height=1700)
        shoot(work / "cmp.html", FIGURES / "report-compare.png")
    cogarch("graph", "draw", "knowledge/paper-18.json", "docs/figures/graph-paper-18.png",
            cwd=ROOT)
    for name in ("report-run.png", "report-compare.png", "graph-paper-18.png"):
        print(f"wrote docs/figures/{name} ({(FIGURES / name).stat().st_size / 1024:.0f} KB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
