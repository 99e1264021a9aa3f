"""What ``cogarch run`` says when a checkpointed run is stopped, and when it is resumed."""

from __future__ import annotations

import json

import numpy as np
from cli_helpers import cli

from cogarch.world import Knowledge, Observation


class StopOnce:
    """Acts on the first visible pair; the first time it reaches step ``AT`` it is Ctrl-C'd."""

    name = "stoponce"
    AT = 1_500
    armed = True  # a class attribute: not in the checkpoint, so the resumed run goes on

    def reset(self, *, knowledge: Knowledge, rng: np.random.Generator, emit=None) -> None:
        self.steps = 0

    def act(self, observation: Observation) -> int:
        if self.steps == self.AT and StopOnce.armed:
            StopOnce.armed = False
            raise KeyboardInterrupt
        self.steps += 1
        return observation.visible.actions[0]

    def learn(self, before: Observation, action: int, after: Observation) -> None:
        pass


def test_ctrl_c_says_what_was_kept_and_resume_says_where_it_continues(tmp_path, capsys):
    StopOnce.armed = True
    ck, out = tmp_path / "run.ck", tmp_path / "result.json"
    args = ["run", "paper-6", "--agent", "tests.test_run_messages:StopOnce", "--steps", "3000",
            "--quiet", "--checkpoint", str(ck), "--checkpoint-every", "1000", "--out", str(out)]
    code, _, err = cli(args, capsys)
    assert code == 130 and ck.exists() and not out.exists()
    assert err.startswith(f"stopped: the checkpoint {ck} keeps the run up to step 1,000 of 3,000")
    again = err.split("To continue from step 1,000: ", 1)[1].split()
    assert again[:2] == ["cogarch", "run"] and again[-2:] == ["--resume", str(ck)]
    code, _, err = cli(again[1:], capsys)  # the command it printed, as printed
    assert code == 0, err
    assert f"note: continuing from step 1,000 of 3,000 (checkpoint {ck})" in err
    assert json.loads(out.read_text())["steps"] == 3000 and not ck.exists()


def test_ctrl_c_before_the_second_checkpoint_continues_from_the_start(tmp_path, capsys):
    StopOnce.armed = True
    ck = tmp_path / "run.ck"
    code, _, err = cli(["run", "paper-6", "--agent", "tests.test_run_messages:StopOnce", "--steps",
                        "3000", "--quiet", "--checkpoint", str(ck), "--checkpoint-every", "2000"],
                       capsys)
    assert code == 130
    assert err.startswith(f"stopped: the checkpoint {ck} keeps the run up to step 0 of 3,000")


def test_ctrl_c_without_a_checkpoint_prints_nothing(capsys):
    StopOnce.armed = True
    code, _, err = cli(["run", "paper-6", "--agent", "tests.test_run_messages:StopOnce", "--steps",
                        "3000", "--quiet"], capsys)
    assert code == 130 and err == ""
