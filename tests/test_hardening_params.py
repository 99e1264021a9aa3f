"""Agent parameters and scenario values: strict, finite, bounded, the same for run and sweep.

Each test names a case an attack run found (silent wrong data or a traceback) and pins the fix.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import Field, ValidationError

from cogarch.agents import agent_params, parameter_models
from cogarch.agents.base import MAX_INT, AgentParams, triple
from cogarch.errors import ScenarioError
from cogarch.scenario.loader import parse_scenario
from tests.cli_helpers import cli

BASE = """format: 1
name: t
steps: 50
sensors: [Food, Shop]
motors: [Eat, Buy]
pains: {hunger: {rate: 0.1}}
resources: {food: {tau: 2}}
rules:
  - {sensor: Food, motor: Eat, relieves: hunger, consumes: food}
  - {sensor: Shop, motor: Buy, restores: food}
"""


def problems(extra: str, *, base: str = BASE) -> list[str]:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(base + extra, source="s.yaml", agent_models=parameter_models)
    return [str(p) for p in info.value.problems]


def replaced(old: str, new: str) -> str:
    assert old in BASE
    return BASE.replace(old, new)


def write(tmp_path: Path, extra: str) -> Path:
    path = tmp_path / "s.yaml"
    path.write_text(BASE + extra, encoding="utf-8")
    return path


# --- silent wrong data: run and sweep/compare validate the same way ---------------------------


def test_nan_agent_parameter_is_exit_2_in_run_and_in_compare(tmp_path, capsys):
    # Before: `run` crashed (ValueError: high <= 0) and compare ran with the default value.
    path = write(tmp_path, "agents: {q: {initial_q: .nan}}\n")
    code, _, err = cli(["run", str(path), "--agent", "q", "--quiet"], capsys)
    assert code == 2 and "11:" in err and "agents.q.initial_q: must be a finite number" in err
    code, _, err = cli(["compare", str(path), "--agents", "q", "--seeds", "1", "--quiet"], capsys)
    assert code == 2 and "agents.q.initial_q" in err


def test_infinite_agent_parameter_is_exit_2_in_run_and_in_sweep(tmp_path, capsys):
    # Before: `run` ran with bias_scale = inf, `sweep` raised a traceback in the worker.
    path = write(tmp_path, "agents: {ml: {bias_scale: .inf}}\n")
    code, _, err = cli(["run", str(path), "--quiet"], capsys)
    assert code == 2 and "agents.ml.bias_scale: must be a finite number" in err
    code, _, err = cli(
        ["sweep", "--scenarios", str(path), "--agents", "ml", "--seeds", "1",
         "--out", str(tmp_path / "out"), "--quiet"],
        capsys,
    )
    assert code == 2 and "agents.ml.bias_scale" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("block", "field"),
    [
        ("ml: {boredom_passes: '3'}", "agents.ml.boredom_passes: expected an integer"),
        ("falcon: {bounded: 'no'}", "agents.falcon.bounded"),
        ("ml: {eta: '0.3'}", "agents.ml.eta: expected a number"),
        ("ml: {boredom_passes: 2.0}", "agents.ml.boredom_passes: expected an integer"),
        ("q: {alpha: true}", "agents.q.alpha: expected a number"),
    ],
)
def test_agent_parameters_are_strictly_typed(block, field):
    assert any(field in p for p in problems(f"agents: {{{block}}}\n"))


def test_falcon_negative_choice_parameters_are_refused_not_a_zero_division():
    found = problems("agents: {falcon: {choice_alpha: [-1, -1, -1]}}\n")
    assert any("agents.falcon.choice_alpha[0]: must be > 0" in p for p in found)


@pytest.mark.parametrize("value", ["1e11", "100000000000"])
def test_falcon_capacity_is_bounded_before_any_allocation(value):
    found = problems(f"agents: {{falcon: {{capacity: {value}}}}}\n")
    assert any("agents.falcon.capacity" in p for p in found)


def test_parameter_triples_come_from_yaml_lists():
    params = agent_params("falcon", {"vigilance": [0.1, 0.2, 0.3]})
    assert params.vigilance == (0.1, 0.2, 0.3)  # type: ignore[attr-defined]


def test_fields_added_by_any_agent_inherit_strict_finite_bounded_checks():
    class Later(AgentParams):
        rate: float = 1.0
        count: int = 1
        trio: triple(ge=0.0) = (0.0, 0.0, 0.0)  # type: ignore[valid-type]
        bounded: int = Field(default=1, le=10)

    assert Later.model_validate({"rate": 2, "count": 3, "trio": [1, 2, 3]}).trio == (1.0, 2.0, 3.0)
    for bad in (
        {"rate": float("nan")},
        {"rate": float("-inf")},
        {"rate": "1.0"},
        {"count": "3"},
        {"count": True},
        {"count": MAX_INT + 1},
        {"trio": [0.0, float("inf"), 0.0]},
        {"trio": [0.0, -1.0, 0.0]},
        {"other": 1},
    ):
        with pytest.raises(ValidationError):
            Later.model_validate(bad)


# --- scenario values: no traceback, no non-finite result ---------------------------------------


def test_empty_int_tag_is_an_error_not_an_index_error():
    found = problems("", base=replaced("steps: 50", 'steps: !!int ""'))
    assert found == ["s.yaml:3:8: steps: '' is not a valid !!int"]


def test_integer_of_5000_digits_is_refused_before_it_is_built():
    found = problems("", base=replaced("{tau: 2}", "{tau: 2, initial_used: " + "9" * 5000 + "}"))
    assert any("number too long (5,000 characters" in p for p in found)
    assert all(len(p) < 300 for p in found)


def test_sexagesimal_integers_are_strings_not_a_huge_number():
    found = problems("seed: 1" + ":1" * 40 + "\n")
    assert any("seed: expected an integer" in p for p in found)


def test_initial_used_above_float_range_is_refused_not_an_overflow():
    found = problems("", base=replaced("{tau: 2}", "{tau: 2, initial_used: " + "9" * 90 + "}"))
    assert any("initial_used: must be <= 1000000000" in p for p in found)


def test_huge_pain_rate_is_refused_so_results_stay_finite():
    # Before: rate 1e308 with max 1e308 wrote "tail_pain": Infinity into the result JSON.
    reasons = " ".join(problems("", base=replaced("{rate: 0.1}", "{rate: 1e308, max: 1e308}")))
    assert "pains.hunger.rate: must be <= 1000000" in reasons
    assert "pains.hunger.max: must be <= 1000000" in reasons


def test_a_megabyte_key_gives_a_short_message():
    found = problems("k" + "x" * 1_000_000 + ": 1\n")
    assert found and all(len(p) < 1_000 for p in found)


def test_control_characters_in_messages_are_escaped(tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text(BASE + '"\\e[31mred": 1\n', encoding="utf-8")
    code, _, err = cli(["validate", str(path)], capsys)
    assert code == 2 and "\x1b" not in err and "\\x1b" in err


def test_a_crash_in_one_file_does_not_stop_validate(tmp_path, capsys, monkeypatch):
    import cogarch.scenario as scenario_pkg

    good, bad = write(tmp_path, ""), tmp_path / "bad.yaml"
    bad.write_text(BASE, encoding="utf-8")
    real = scenario_pkg.load_located  # what validate reads a file with

    def flaky(path, **kwargs):
        if Path(path).name == "bad.yaml":
            raise RecursionError("simulated")
        return real(path, **kwargs)

    monkeypatch.setattr(scenario_pkg, "load_located", flaky)
    code, out, err = cli(["validate", str(bad), str(good)], capsys)
    assert code == 2
    assert f"{good}: ok" in out
    assert "bad.yaml: could not be checked (internal error RecursionError" in err


@pytest.mark.parametrize("text", ["", "# only a comment\n"])
def test_an_empty_params_file_says_empty_params_file(tmp_path, capsys, text):
    """Issue 32: the message named the file a scenario."""
    params = tmp_path / "p.yaml"
    params.write_text(text)
    code, _, err = cli(["run", "paper-6", "--agent", "q", "--params", str(params),
                        "--steps", "10", "--quiet"], capsys)
    assert code == 2, err
    assert "empty params file" in err and "scenario" not in err, err


ROOT = Path(__file__).resolve().parent.parent


def _float_extremes(cls: type) -> list[tuple[str, object]]:
    """(field, value) at each open end of each float parameter: the bound, or the tiniest
    positive float where the field must only be > 0."""
    from annotated_types import Ge, Gt, Le, Lt

    from cogarch.agents.base import MAX_FLOAT

    out: list[tuple[str, object]] = []
    for name, f in cls.model_fields.items():  # type: ignore[attr-defined]
        if f.annotation not in (float, float | None):
            continue
        lower = [m for m in f.metadata if isinstance(m, Gt | Ge)]
        if not any(isinstance(m, Lt | Le) for m in f.metadata):
            out.append((name, MAX_FLOAT))
        if not lower:
            out.append((name, -MAX_FLOAT))
        elif any(isinstance(m, Gt) and m.gt == 0 for m in lower):
            out.append((name, 5e-324))
    return out


def test_a_huge_float_parameter_is_refused_naming_it(tmp_path, capsys):
    """Issue 25's attack, finding F2:
    every float parameter bounded so that what it reaches stays finite."""
    text = (ROOT / "scenarios" / "two-pains.yaml").read_text()
    path = tmp_path / "s.yaml"
    path.write_text(
        text + "agents: {dyna: {initial_q: 1.0e308}, falcon: {contribution: [1.0e308, 1, 1]}}\n"
    )
    code, out, err = cli(["validate", str(path)], capsys)
    assert code == 2
    assert "agents.dyna.initial_q: must be at most 1,000,000 in magnitude" in out + err
    assert "agents.falcon.contribution: must be at most 1,000,000" in out + err
    code, _, err = cli(
        ["run", "paper-6", "-a", "dyna", "--set", "initial_q=1.0e+308", "--steps", "20",
         "--quiet"],
        capsys,
    )
    assert code == 2 and "initial_q: must be at most 1,000,000" in err


@pytest.mark.slow
@pytest.mark.parametrize("agent", ["q", "dyna", "falcon", "ml", "oracle"])
def test_every_float_parameter_at_its_bound_keeps_the_run_finite(agent):
    """Issue 25's attack, finding F2:
    every float parameter bounded so that what it reaches stays finite."""
    import json as json_module
    import warnings

    import numpy as np

    from cogarch.agents import AGENTS
    from cogarch.run.loop import run_spec
    from cogarch.run.spec import RunSpec
    from cogarch.scenario.builtin import resolve_scenario

    sc = resolve_scenario("paper-6")
    cases = _float_extremes(AGENTS[agent].classes()[1])
    if agent == "falcon":
        cases += [("contribution", [1e6] * 3), ("choice_alpha", [1e6] * 3),
                  ("choice_alpha", [5e-324] * 3)]
    assert cases
    for name, value in cases:
        events: list = []
        spec = RunSpec.build(sc, agent=agent, steps=300, overrides={name: value})
        with warnings.catch_warnings(), np.errstate(over="raise", invalid="raise",
                                                    divide="raise"):
            warnings.simplefilter("error")
            result = run_spec(spec, scenario=sc, emit=events.append)
        json_module.dumps(result.record, allow_nan=False)  # no NaN or infinity anywhere
        for e in events:
            json_module.dumps(e.to_dict(), allow_nan=False)
