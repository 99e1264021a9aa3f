"""cogarch compare's request: checked in one place, before any scenario is read."""

from __future__ import annotations

import pytest

from cogarch.cli.compare_request import CompareRequest
from cogarch.errors import UsageError


def test_a_checked_request_plans_every_agent_on_every_seed():
    plan = CompareRequest(agents="ml,q@cogarch-0.1", seed_list="3,4,5", mode="normal",
                          sets=("q.epsilon=0.2",), workers=1).check()
    assert plan.agents == ("ml", "q@cogarch-0.1") and plan.seeds == [3, 4, 5]
    assert plan.runs == 6 and plan.mode == "normal"
    assert plan.overrides == {"ml": {}, "q": {"epsilon": 0.2}}
    assert CompareRequest(agents="ml", workers=1).check().runs == 5  # the default seeds


@pytest.mark.parametrize(
    ("request_", "said"),
    [
        (CompareRequest(agents="ml,nobody"), "--agents: unknown agent 'nobody'"),
        (CompareRequest(mode="sideways"), "mode 'sideways': expected normal or graded"),
        (CompareRequest(seeds=0), "seeds 0: expected 1 to"),
        (CompareRequest(steps=0), "steps 0: expected 1 to"),
        (CompareRequest(sets=("nope",)), "set 'nope': expected KEY=VALUE"),
        (CompareRequest(workers=1, connect_timeout=0), "--connect-timeout 0"),
    ],
    ids=["agent", "mode", "seeds", "steps", "set", "timeout"],
)
def test_a_bad_option_is_a_usage_error_naming_it(request_, said):
    """A FieldError (a UsageError) names its field; the CLI shows it as the flag."""
    with pytest.raises(UsageError, match=said):
        request_.check()
