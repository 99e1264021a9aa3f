"""cogarch sweep's request: flags over the sweep file, checked and planned in one place."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.cli.sweep_request import SweepRequest
from cogarch.errors import UsageError


def test_flags_win_over_the_file_and_every_run_is_planned(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text("name: small\nlevels: [2, 3]\nmodes: [normal]\nagents: [oracle]\n"
                    "seeds: 2\nsteps: 20\n")
    plan = SweepRequest(spec_file=spec, agents="oracle,q", sets=("q.epsilon=0.2",),
                        workers=1).check()
    assert len(plan.tasks) == 2 * 1 * 2 * 2  # levels x modes x agents x seeds
    assert {t.label for t in plan.tasks} == {"oracle", "q"}
    assert all(dict(t.overrides) == {"epsilon": 0.2} for t in plan.tasks if t.agent == "q")
    assert plan.title == "sweep small" and plan.out_dir == Path("runs") / "small"
    assert plan.manifest_specs[0]["agents"] == ["oracle", "q"]


@pytest.mark.parametrize(
    ("request_", "said"),
    [
        (SweepRequest(levels="x"), "--levels 'x': expected integers"),
        (SweepRequest(levels="2", agents="oracle", workers=0), "workers 0: expected 1 to"),
        (SweepRequest(levels="2", agents="oracle", sets=("nope",)), "expected KEY=VALUE"),
    ],
    ids=["levels", "workers", "set"],
)
def test_a_bad_option_is_a_usage_error_naming_it(request_, said):
    with pytest.raises(UsageError, match=said):
        request_.check()
