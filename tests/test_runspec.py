"""RunSpec resolves a run once: defaults, limits, NAME@PRESET and --set overrides."""

from __future__ import annotations

import hashlib
import json

import pytest

from cli_helpers import cli
from cogarch.agents import AGENTS, AgentEntry, AgentParams, AgentSpec
from cogarch.agents.random import RandomAgent
from cogarch.errors import FieldError
from cogarch.run.loop import run
from cogarch.run.overrides import parse_overrides
from cogarch.run.spec import RunSpec, scenario_hash
from cogarch.scenario.builtin import chain_scenario
from cogarch.scenario.model import MAX_STEPS, check_mode, check_seed, check_steps


class PresetParams(AgentParams):
    """A test agent's parameters with a ``preset`` (no shipped agent has one yet)."""

    preset: str = "paper"
    speed: float = 1.0


class PresetAgent(RandomAgent):
    name = "presetty"

    def __init__(self, params: PresetParams | None = None) -> None:
        self.params = params or PresetParams()


@pytest.fixture
def presetty(monkeypatch):
    entry = AgentEntry("presetty", "test agent", __name__, "PresetAgent", "PresetParams")
    monkeypatch.setitem(AGENTS, "presetty", entry)
    return entry


def test_defaults_come_from_the_scenario():
    sc = chain_scenario(3)
    spec = RunSpec.build(sc, agent="random")
    assert (spec.mode, spec.seed, spec.steps) == (sc.environment.mode, sc.seed, sc.steps)
    assert spec.label == "random" and spec.overrides == ()


def test_run_ids_without_overrides_are_the_ones_they_always_were():
    sc = chain_scenario(3)
    spec = RunSpec.build(sc, agent="ml", mode="graded", seed_index=2, seed=7, steps=500)
    key = f"{scenario_hash(sc)}|ml|graded|7|500"
    digest = hashlib.sha256(key.encode("utf-8")).hexdigest()[:10]
    assert spec.run_id == f"paper-3.graded.ml.s002.{digest}"


def test_overrides_name_a_different_run_and_are_recorded():
    sc = chain_scenario(3)
    plain = RunSpec.build(sc, agent="ml", steps=300, seed=1)
    tuned = RunSpec.build(sc, agent="ml", steps=300, seed=1, overrides={"eta": 0.5})
    assert tuned.run_id != plain.run_id and tuned.params().eta == 0.5
    record = run(sc, "ml", steps=300, seed=1, overrides={"eta": 0.5}).record
    assert record["agent"] == "ml" and record["overrides"] == {"eta": 0.5}
    assert "overrides" not in run(sc, "ml", steps=300, seed=1).record


def test_a_record_says_what_ran_its_preset_and_every_parameter():
    sc = chain_scenario(3)
    data = sc.model_dump(mode="json")
    data["agents"] = {"ml": {"preset": "extended", "eta": 0.3}}
    from cogarch.scenario.model import Scenario

    ext = Scenario.model_validate(data)
    record = run(ext, "ml", steps=200, seed=1).record
    # The preset set in the scenario's block names the run, as ml@extended would.
    assert record["agent"] == "ml@extended"
    assert record["params"]["preset"] == "extended" and record["params"]["eta"] == 0.3
    plain = run(sc, "ml", steps=200, seed=1).record
    assert plain["agent"] == "ml" and plain["params"]["preset"] == "paper"
    assert plain["params"]["eta"] == RunSpec.build(sc, agent="ml").params().eta


def test_limits_are_checked_with_the_field_named():
    assert check_steps(MAX_STEPS) == MAX_STEPS and check_seed(0) == 0
    assert check_mode("graded") == "graded"
    with pytest.raises(FieldError, match=r"^steps 0: expected 1 to 100,000,000$"):
        check_steps(0)
    with pytest.raises(FieldError, match=r"^seed -1: expected 0 to 2\*\*63 - 1$"):
        check_seed(-1)
    with pytest.raises(FieldError, match=r"^mode 'fast': expected normal or graded$") as err:
        RunSpec.build(chain_scenario(3), agent="random", mode="fast")
    assert err.value.named("--mode") == "--mode 'fast': expected normal or graded"


def test_preset_needs_an_agent_with_a_preset_parameter(presetty):
    with pytest.raises(FieldError, match="agent 'random' has no presets"):
        AgentSpec.parse("random@paper")
    with pytest.raises(FieldError, match="expected NAME or NAME@PRESET"):
        AgentSpec.parse("presetty@")
    spec = RunSpec.build(chain_scenario(3), agent="presetty@fast", steps=50)
    assert spec.label == "presetty@fast" and spec.params().preset == "fast"
    assert ".presetty@fast." in spec.run_id
    record = run(chain_scenario(3), "presetty@fast", steps=50).record
    assert record["agent"] == "presetty@fast" and record["overrides"] == {"preset": "fast"}


def test_parse_overrides_applies_keys_to_all_or_one_agent():
    got = parse_overrides(["eta=0.3", "q.bins=[1, 2]", "ml.rule=sarsa"], ["ml", "q"])
    assert got == {"ml": {"eta": 0.3, "rule": "sarsa"}, "q": {"eta": 0.3, "bins": [1, 2]}}
    for bad, why in [("eta", "expected KEY=VALUE"), ("x.eta=1", "agent 'x' is not in this run"),
                     ("eta=[1", "not a YAML scalar")]:
        with pytest.raises(FieldError, match=why):
            parse_overrides([bad], ["ml"])


def test_bad_override_values_name_the_parameter():
    with pytest.raises(FieldError, match="agent 'ml' has no parameter 'nonsense'"):
        RunSpec.build(chain_scenario(3), agent="ml", overrides={"nonsense": 1})


def test_cli_set_and_preset(tmp_path, capsys):
    out = tmp_path / "r.json"
    code, _, err = cli(["run", "paper-6", "--steps", "200", "--set", "eta=0.5", "-q", "--out",
                        str(out)], capsys)
    assert code == 0, err
    assert json.loads(out.read_text())["overrides"] == {"eta": 0.5}
    code, _, err = cli(["run", "paper-6", "--agent", "random@paper", "--steps", "5"], capsys)
    assert code == 2 and "--agent: 'random@paper': agent 'random' has no presets" in err
    code, _, err = cli(["run", "paper-6", "--agent", "ml@extended", "--steps", "200", "-q",
                        "--out", str(out)], capsys)
    assert code == 0, err
    assert json.loads(out.read_text())["agent"] == "ml@extended"
    code, _, err = cli(["run", "paper-6", "--steps", "5", "--set", "zz=1"], capsys)
    assert code == 2 and "--set: agent 'ml' has no parameter 'zz'" in err
    code, _, err = cli(["compare", "paper-6", "--agents", "random,q", "--steps", "50",
                        "--seeds", "1", "--workers", "1", "--set", "q.bins=3", "-q"], capsys)
    assert code == 0, err


#: Run ids computed before RunSpec held one parsed agent spec: sweep folders and the
#: reproduction's work folder are keyed by them, so they must never change.
KNOWN_IDS = [
    ("p6", {"agent": "ml"}, "paper-6.graded.ml.s000.ca2675350d"),
    ("p6", {"agent": "ml@extended", "seed_index": 4, "seed": 11, "steps": 3000, "mode": "normal"},
     "paper-6.normal.ml@extended.s004.d126ca556f"),
    ("p6", {"agent": "ml", "overrides": {"preset": "extended"}},
     "paper-6.graded.ml@extended.s000.2b612da5f1"),
    ("p6", {"agent": "ml@extended", "overrides": {"preset": "extended"}},
     "paper-6.graded.ml@extended.s000.2b612da5f1"),
    ("p6", {"agent": "ml@extended", "overrides": {"eta": 0.5}},
     "paper-6.graded.ml@extended.s000.ac24fa365b"),
    ("p6", {"agent": "q", "overrides": {"bins": 3, "alpha": 0.2}},
     "paper-6.graded.q.s000.1c92820d21"),
    ("p6", {"agent": "falcon@cogarch-0.1", "seed": 2},
     "paper-6.graded.falcon@cogarch-0.1.s000.f6749f8a3e"),
    ("p6", {"agent": "dyna", "mode": "graded", "steps": 800},
     "paper-6.graded.dyna.s000.a09a029f67"),
    ("block", {"agent": "ml", "seed": 1, "steps": 200},
     "paper-3.graded.ml@extended.s000.338d91e89d"),
    ("block", {"agent": "ml@paper", "seed": 1, "steps": 200},
     "paper-3.graded.ml@paper.s000.5c927c77e3"),
]


def _block_scenario():
    """paper-3 whose ``agents.ml`` block sets the preset extended and eta."""
    from cogarch.scenario.model import Scenario

    data = chain_scenario(3).model_dump(mode="json")
    data["agents"] = {"ml": {"preset": "extended", "eta": 0.3}}
    return Scenario.model_validate(data)


@pytest.mark.parametrize(("scenario", "kwargs", "run_id"), KNOWN_IDS)
def test_run_ids_are_the_ones_they_always_were(scenario, kwargs, run_id):
    from cogarch.scenario.builtin import builtin_scenario

    sc = builtin_scenario("paper-6") if scenario == "p6" else _block_scenario()
    spec = RunSpec.build(sc, **kwargs)
    assert spec.run_id == run_id
    assert run_id.startswith(f"{sc.name}.{spec.mode}.{spec.label}.s")


def test_the_preset_is_held_once_whether_named_or_set():
    sc = chain_scenario(3)
    named = RunSpec.build(sc, agent="ml@extended", overrides={"eta": 0.5})
    set_ = RunSpec.build(sc, agent="ml", overrides={"preset": "extended", "eta": 0.5})
    for spec in (named, set_):
        assert spec.agent_spec == AgentSpec("ml", "extended") and spec.agent == "ml"
        assert spec.overrides == (("eta", 0.5),)
        assert spec.set_params() == {"eta": 0.5, "preset": "extended"}
        assert spec.params().preset == "extended" and spec.label == "ml@extended"
    assert named == set_ and named.run_id == set_.run_id
    parsed = RunSpec.build(sc, agent=AgentSpec.parse("ml@extended"), overrides={"eta": 0.5})
    assert parsed == named


def test_a_set_preset_contradicting_the_named_one_is_refused():
    # It ran the set preset under the named one's label.
    with pytest.raises(FieldError, match=r"^set: preset=paper contradicts the agent "
                                         r"'ml@extended': give the preset once$"):
        RunSpec.build(chain_scenario(3), agent="ml@extended", overrides={"preset": "paper"})


def test_set_values_are_yaml_1_2_like_scenario_files(capsys, tmp_path):
    """Issue 25's attack, finding F18 and issue 22 item 5:
    --set read like a scenario file, clear messages."""
    from cogarch.run.overrides import parse_overrides

    got = parse_overrides(["eta=1e-3", "x=1E6", "y=[1e-3, 2]", "z=sarsa", "w=true"], ["ml"])
    assert got == {"ml": {"eta": 0.001, "x": 1e6, "y": [0.001, 2], "z": "sarsa", "w": True}}
    out = tmp_path / "r.json"
    code, _, err = cli(["run", "paper-6", "--steps", "20", "--quiet", "--set", "eta=1e-3",
                        "--out", str(out)], capsys)
    assert code == 0, err
    assert json.loads(out.read_text())["overrides"] == {"eta": 0.001}


@pytest.mark.parametrize(
    ("value", "said"),
    [("[" * 10_000, "nesting depth"), ("9" * 5000, "number too long"),
     ("[" * 40 + "]" * 40, "nested more than 32 levels deep"), ("1\nq: 2", "spans lines")],
    ids=["brackets", "digits", "deep-list", "newline"],
)
def test_set_values_with_deep_brackets_or_long_numbers_are_errors(capsys, value, said):
    """Issue 25's attack, finding F9: --set values bounded like a scenario file's."""
    code, _, err = cli(["run", "paper-6", "--steps", "20", "--quiet", "--set", f"eta={value}"],
                       capsys)
    assert code == 2, err
    assert err.startswith("error: --set ") and said in err and "Traceback" not in err
    assert len(err) < 1000


def test_set_of_an_unknown_key_lists_the_keys_with_did_you_mean(capsys):
    """Issue 25's attack, finding issue 22 item 5:
    --set and --agent errors name the option and the choices."""
    code, _, err = cli(["run", "paper-6", "--steps", "20", "--quiet", "--set", "et=0.3"], capsys)
    assert code == 2
    assert "agent 'ml' has no parameter 'et' (did you mean 'eta'? its parameters: " in err
    assert "eta_failure" in err and "Extra inputs" not in err


def test_a_bad_preset_names_agent_not_set(capsys):
    """Issue 25's attack, finding issue 22 item 5:
    --set and --agent errors name the option and the choices."""
    code, _, err = cli(["run", "paper-6", "--agent", "falcon@nope", "--steps", "20", "--quiet"],
                       capsys)
    assert code == 2
    assert err.startswith("error: --agent: 'falcon@nope': unknown preset 'nope'")
    assert "--set" not in err
