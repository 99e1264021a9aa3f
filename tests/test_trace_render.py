"""The step renderer on recorded consoles: what a user sees, in colour and as plain text."""

from __future__ import annotations

import io
import re
from dataclasses import replace

from rich.console import Console
from trace_samples import HUNGER, chain_event, falcon_event, ml_events

from cogarch.events import PainReading, StepEvent
from cogarch.trace import TracePrinter, Window, plan_chain, render_step
from cogarch.trace.render import BAR_WIDTH, bar

ANSI = re.compile(r"\x1b\[")


def recorded(*, colour: bool) -> Console:
    return Console(record=True, width=100, force_terminal=colour, color_system="standard"
                   if colour else None, file=io.StringIO())


def plain(console: Console) -> str:
    return console.export_text(styles=False)


def test_plan_is_a_chain_from_the_winner_down_to_the_action():
    assert plan_chain(("pain:hunger", "goal:Eat@Food", "goal:Buy@Grocery")) == (
        "hunger <- Eat@Food <- Buy@Grocery")
    assert plan_chain(("abstract:food", "goal:Buy@Grocery")) == "lack of food <- Buy@Grocery"


def test_bars_scale_to_one_or_the_largest_pain():
    assert bar(0.5, 1.0) == "█" * (BAR_WIDTH // 2) + "░" * (BAR_WIDTH // 2)
    assert bar(0.0, 1.0) == "░" * BAR_WIDTH
    assert bar(2.0, 1.0) == "█" * BAR_WIDTH


def test_an_ml_step_shows_pains_winner_plan_action_outcome_and_learning():
    c = recorded(colour=False)
    c.print(render_step(chain_event()))
    lines = plain(c).splitlines()
    assert lines[0] == "step 12  ml  Buy@Grocery  planned"
    assert re.fullmatch(r"  pains    hunger       █{12}░{8} 0\.62 ≥ 0\.20 ◀ winner", lines[1])
    assert re.fullmatch(r"           lack of food █{3}░{17} 0\.14 < 0\.40", lines[2])
    assert lines[3] == "  why      planned: hunger 0.62 ≥ 0.20 is the only pain at its threshold"
    assert lines[4] == "  plan     hunger <- Eat@Food <- Buy@Grocery"
    assert lines[5] == "  did      Buy@Grocery (planned) -> food +0.22"
    assert lines[6] == ("  learned  ~ weight goal:Buy@Grocery -restores-> resource:food w=0.6 "
                        "(strengthened)")
    assert len(lines) == 7


def test_a_falcon_step_shows_top_q_values_td_error_and_categories():
    c = recorded(colour=False)
    c.print(render_step(falcon_event()))
    text = plain(c)
    assert "  Q        Eat@Food 0.812 | Buy@Grocery 0.600 | Work@Office 0.400\n" in text
    assert "Play@Sandbox" not in text  # only the top three
    assert "  TD       error -0.0421, 14 categories\n" in text
    assert "  did      Eat@Food (exploit) -> hunger -0.50\n" in text
    assert "  learned  * category 14 (new)\n" in text
    assert "plan" not in text


def test_colour_on_a_terminal_and_none_in_a_file():
    tty, file = io.StringIO(), io.StringIO()
    Console(file=tty, force_terminal=True, width=100).print(render_step(chain_event()))
    Console(file=file, width=100).print(render_step(chain_event()))  # not a terminal
    assert ANSI.search(tty.getvalue())
    assert not ANSI.search(file.getvalue())
    assert ANSI.sub("", re.sub(r"\x1b\[[0-9;]*m", "", tty.getvalue())) == file.getvalue()


def test_learned_items_are_highlighted_by_kind():
    c = recorded(colour=True)
    c.print(render_step(ml_events()[1]))
    styled = c.export_text(styles=True)
    # New edges and abstract pains are bold; the escape sequence opens before the item.
    assert re.search(r"\x1b\[1;32m\+ edge goal:Eat@Food -relieves-> pain:hunger", styled)
    assert re.search(r"\x1b\[1;35m\+ abstract pain abstract:food", styled)


def test_level_all_prints_every_step_in_the_window():
    c = recorded(colour=False)
    printer = TracePrinter(c, level="all", window=Window(1, 4))
    for e in ml_events():
        printer(e)
    heads = [ln for ln in plain(c).splitlines() if ln.startswith("step ")]
    assert [h.split()[1] for h in heads] == ["1", "2", "3"]


def test_level_events_prints_learning_first_wins_and_first_kinds_with_the_reason():
    c = recorded(colour=False)
    printer = TracePrinter(c, level="events")
    for e in ml_events():
        printer(e)
    text = plain(c)
    heads = [ln.split()[1] for ln in text.splitlines() if ln.startswith("step ")]
    # 0: first curious; 1: learned; 2: hunger's first win, first planned; 3: lack of food's
    # first win; 4: nothing new; 5: hunger again, but the first bored step.
    assert heads == ["0", "1", "2", "3", "5"]
    assert printer.shown == 5
    shown = [ln for ln in text.splitlines() if ln.startswith("  shown    ")]
    assert shown == [
        "  shown    first curious step",
        "  shown    learned something new",
        "  shown    hunger wins for the first time; first planned step",
        "  shown    lack of food wins for the first time",
        "  shown    first bored step",
    ]


def test_an_agent_without_pain_readings_shows_its_winner():
    c = recorded(colour=False)
    c.print(render_step(StepEvent(step=0, agent="oracle", action="Eat@Food", reason="oracle",
                                  winner=HUNGER, plan=(HUNGER, "goal:Eat@Food"))))
    assert plain(c).splitlines()[1:] == [
        "  winner   hunger",
        "  why      oracle: the plan through the true rules for the strongest pain that has one",
        "  plan     hunger <- Eat@Food",
        "  did      Eat@Food (oracle) -> nothing",
    ]


def test_pains_above_one_rescale_the_bars():
    c = recorded(colour=False)
    c.print(render_step(StepEvent(step=0, agent="ml", action="Eat@Food", reason="planned",
                                  pains=(PainReading(HUNGER, 2.0, True),
                                         PainReading("abstract:food", 1.0, False)),
                                  winner=HUNGER)))
    lines = plain(c).splitlines()
    assert "█" * BAR_WIDTH in lines[1]
    assert "█" * (BAR_WIDTH // 2) + "░" * (BAR_WIDTH // 2) in lines[2]


def test_every_kind_of_choice_is_explained_where_it_happens():
    c = recorded(colour=False)
    for e in ml_events():
        c.print(render_step(e), soft_wrap=True)
    text = plain(c)
    assert "  why      curious: no pain is at its threshold, so it tries pairs" in text
    assert ("  why      planned: lack of food 0.45 ≥ 0.40 is the strongest of 2 pains at their "
            "thresholds") in text
    # Step 5: hunger wins below its threshold: the agent is bored; the abstract pain sits just
    # under its own threshold, shown with enough digits not to read as a tie.
    assert "step 5  ml  Eat@Food  bored\n" in text
    assert "lack of food ████████░░░░░░░░░░░░ 0.3996 < 0.40\n" in text
    assert ("  why      bored: no pain is at its threshold and curiosity is bored (its last "
            "passes taught nothing), so it serves its strongest primitive pain, hunger") in text
    assert "  did      Eat@Food (bored) -> hunger -0.04" in text


def test_rl_and_baseline_reasons_are_explained():
    from cogarch.trace.explain import why

    falcon = falcon_event()
    assert why(falcon) == (
        "exploit: the highest Q value of the visible pairs: Eat@Food 0.812, ahead of "
        "Buy@Grocery 0.600, Work@Office 0.400 and 2 more")
    explored = replace(falcon, reason="explore", action="Play@Sandbox")
    assert why(explored) == (
        "explore: a random action instead of its best (epsilon-greedy); its best was Eat@Food "
        "(0.812)")
    for reason, words in (("explore", "instead of its best"), ("random", "uniformly random"),
                          ("oracle", "true rules")):
        event = StepEvent(step=0, agent="x", action="Eat@Food", reason=reason)
        assert words in why(event)
    exploring = StepEvent(step=0, agent="ml", action="Eat@Food", reason="exploring",
                          pains=(PainReading(HUNGER, 0.5, True, 0.2),), winner=HUNGER)
    assert why(exploring) == (
        "exploring: no learned goal serves hunger yet, so it tries a pair for it")


def test_ppo_explore_and_exploit_say_it_samples_its_policy_not_epsilon_greedy():
    from cogarch.trace.explain import why

    for agent in ("ppo", "ppo@custom"):
        explore = why(StepEvent(step=0, agent=agent, action="Eat@Food", reason="explore"))
        exploit = why(StepEvent(step=0, agent=agent, action="Eat@Food", reason="exploit"))
        assert "epsilon" not in explore and "not its most probable" in explore
        assert "Q value" not in exploit and "most probable visible pair" in exploit
    assert "epsilon-greedy" in why(StepEvent(step=0, agent="dqn", action="E@F", reason="explore",
                                             q_values=(("E@F", 0.1),)))


def test_a_long_trace_line_is_never_wrapped_by_the_printer():
    c = Console(record=True, width=40, file=io.StringIO())
    TracePrinter(c)(chain_event())
    assert ("  learned  ~ weight goal:Buy@Grocery -restores-> resource:food w=0.6 "
            "(strengthened)") in plain(c).splitlines()


def test_an_exploit_tie_broken_the_other_way_names_the_chosen_action_first():
    from cogarch.trace.explain import why

    tied = replace(falcon_event(), action="Buy@Grocery",
                   q_values=(("Eat@Food", 0.5), ("Buy@Grocery", 0.5)))
    assert why(tied).endswith(": Buy@Grocery 0.500, ahead of Eat@Food 0.500")


def test_a_plug_in_without_q_values_is_not_explained_in_rl_words():
    from cogarch.trace.explain import why

    for reason in ("exploit", "explore"):
        text = why(StepEvent(step=0, agent="mypkg.agents:Greedy", action="Eat@Food",
                             reason=reason))
        assert "Q value" not in text and "epsilon" not in text and "RL" not in text
    assert why(StepEvent(step=0, agent="x", action="E@F", reason="exploit")) == (
        "exploit: the action it rates best so far")


def test_a_plug_in_gives_its_own_sentence():
    from cogarch.trace.explain import why

    event = StepEvent(step=0, agent="mypkg.agents:Greedy", action="Eat@Food", reason="exploit",
                      why="Eat@Food relieved hunger\x1b[31m most often\nso far",
                      q_values=(("Eat@Food", 1.0),))
    assert why(event) == "exploit: Eat@Food relieved hunger\\x1b[31m most often so far"


def test_ml_names_the_goals_it_weighed_and_their_scores():
    from cogarch.trace.explain import why

    meal = "abstract:meal"
    event = StepEvent(
        step=3, agent="ml", action="Cook@Stove", reason="planned",
        pains=(PainReading(HUNGER, 0.1, True, 0.2), PainReading(meal, 0.45, False, 0.4)),
        winner=meal, plan=(meal, "goal:Cook@Stove"),
        alternatives=(("goal:Cook@Stove", 0.81), ("goal:Buy@Shop", 0.4)),
    )
    assert why(event) == (
        "planned: lack of meal 0.45 ≥ 0.40 is the only pain at its threshold; it weighed the "
        "goals serving it (weight × availability): Cook@Stove 0.810, ahead of Buy@Shop 0.400")
    # Stored and read back: the alternatives survive; an event without them stores no key.
    assert event.to_dict()["alternatives"] == (("goal:Cook@Stove", 0.81), ("goal:Buy@Shop", 0.4))
    assert "alternatives" not in replace(event, alternatives=()).to_dict()
    assert "why" not in event.to_dict()


MEAL = """\
format: 1
name: meal
steps: 1500
sensors: [Food, Stove, Shop]
motors: [Eat, Cook, Buy]
pains:
  hunger: {rate: 0.02}
resources:
  meal: {tau: 3.0}
rules:
  - {sensor: Food, motor: Eat, relieves: hunger, consumes: meal}
  - {sensor: Stove, motor: Cook, restores: meal, amount: 1}
  - {sensor: Shop, motor: Buy, restores: meal, amount: 2}
"""


def test_a_real_ml_trace_names_both_rules_that_restore_meal(tmp_path, capsys):
    from cli_helpers import cli

    from cogarch.trace.jsonl import read_trace

    scenario, trace = tmp_path / "meal.yaml", tmp_path / "meal.jsonl"
    scenario.write_text(MEAL)
    code, _, err = cli(["run", str(scenario), "--quiet", "--trace-file", str(trace),
                        "--out", str(tmp_path / "traced.json")], capsys)
    assert code == 0, err
    weighed = [e for e in read_trace(trace).events if e.alternatives]
    assert weighed, "no step weighed the two rules that restore meal"
    for event in weighed:
        assert event.winner == "abstract:meal"
        assert {a for a, _ in event.alternatives} == {"goal:Cook@Stove", "goal:Buy@Shop"}
        assert event.alternatives[0][0] == event.plan[1]  # the one taken comes first
        scores = [s for _, s in event.alternatives]
        assert scores == sorted(scores, reverse=True)
    code, out, _ = cli(["trace", "show", str(trace)], capsys)
    assert "it weighed the goals serving it (weight × availability): " in out
    # Tracing changes nothing of the run itself.
    code, _, _ = cli(["run", str(scenario), "--quiet", "--out", str(tmp_path / "plain.json")],
                     capsys)
    import json

    traced, plain_run = (json.loads((tmp_path / f"{n}.json").read_text())
                         for n in ("traced", "plain"))
    for record in (traced, plain_run):
        record.pop("steps_per_second", None)
        record.pop("elapsed_seconds", None)
    assert traced == plain_run
