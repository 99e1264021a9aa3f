"""Figures: PNGs of the paper's three figures and of a comparison, without pyplot."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from cogarch.errors import UsageError
from cogarch.experiments import plots
from cogarch.experiments.sweep import run_sweep
from cogarch.experiments.backends import SerialBackend
from cogarch.experiments.sweepfile import override, plan
from cogarch.paper import figures

pytest.importorskip("matplotlib")
ROOT = Path(__file__).resolve().parent.parent
PNG = b"\x89PNG\r\n\x1a\n"
SCENARIOS = {2: "paper-2", 3: "paper-3"}


@pytest.fixture(scope="module")
def records():
    tasks = plan(
        override(
            None,
            levels=[2, 3],
            modes=["graded", "normal"],
            agents=["oracle", "random"],
            seeds=2,
            steps=600,
        )
    )
    return run_sweep(tasks, backend=SerialBackend()).records


def size(path: Path) -> tuple[int, int]:
    from matplotlib.image import imread

    h, w = imread(path).shape[:2]
    return w, h


def test_fig2_fig3_fig4_write_pngs(records, tmp_path):
    # Oracle and random have no graph, so Fig. 2 shows only "never learned" markers here.
    figures.fig2(records, tmp_path / "f2.png", scenarios=SCENARIOS, agent="oracle")
    figures.fig3(
        records,
        tmp_path / "f3.png",
        scenarios=SCENARIOS,
        agents=("oracle", "random"),
        thresholds={2: 0.2, 3: 0.2},
    )
    figures.fig4(
        records, tmp_path / "f4.png", scenarios=SCENARIOS, numerator="random", denominator="oracle"
    )
    for name in ("f2.png", "f3.png", "f4.png"):
        assert (tmp_path / name).read_bytes()[:8] == PNG
    assert size(tmp_path / "f3.png")[0] > size(tmp_path / "f2.png")[0]  # two panels side by side
    assert not list(tmp_path.glob(".cogarch-*"))
    mask = os.umask(0o022)
    os.umask(mask)
    assert (tmp_path / "f2.png").stat().st_mode & 0o777 == 0o666 & ~mask


@pytest.mark.slow
def test_plots_never_import_pyplot(tmp_path):
    code = (
        "import sys\n"
        "from pathlib import Path\n"
        "from cogarch.experiments import plots\n"
        "from cogarch.experiments.compare import compare\n"
        "from cogarch.scenario.builtin import chain_scenario\n"
        "cmp = compare(chain_scenario(2), agents=['oracle', 'random'], seeds=2, steps=300)\n"
        f"plots.comparison(cmp, Path({str(tmp_path / 'c.png')!r}), threshold=0.2)\n"
        "assert 'matplotlib.pyplot' not in sys.modules\n"
        "import matplotlib\n"
        "print(matplotlib.get_backend())\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "c.png").read_bytes()[:8] == PNG


def test_missing_matplotlib_is_a_clear_usage_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    monkeypatch.setitem(sys.modules, "matplotlib.backends.backend_agg", None)
    with pytest.raises(UsageError, match=r"pip install 'cogarch\[plot\]'"):
        plots.new_figure(width=2, height=2)


def test_fig2_with_one_level_keeps_its_markers_off_the_edges(records, tmp_path, monkeypatch):
    shown = []
    monkeypatch.setattr(figures, "save", lambda fig, path: shown.append(fig))
    one = {n: name for n, name in list(SCENARIOS.items())[:1]}
    figures.fig2(records, tmp_path / "f2.png", scenarios=one, agent="oracle")
    (ax,) = shown[0].axes
    lo, hi = ax.get_xlim()
    (n,) = one
    assert lo <= n - 1 and hi >= n + 1  # the markers at n -/+ 0.125 sit in the middle
