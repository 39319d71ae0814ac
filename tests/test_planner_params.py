"""A planner's bad parameter is a ConfigError naming the parameter, as a bad env config is (issue 35)."""

from __future__ import annotations

import pytest

from auv_capture_env import make_policy
from auv_capture_env.core.params import ConfigError


@pytest.mark.parametrize(
    ("name", "kwargs", "key"),
    [
        ("apf", {"k_att": 0.0}, "k_att"),
        ("apf", {"eta": -1.0}, "eta"),
        ("apf", {"kick_steps": 0}, "kick_steps"),
        ("astar", {"connectivity": 6}, "connectivity"),
        ("astar", {"cell_size": float("nan")}, "cell_size"),
        ("astar", {"turn_penalty": -0.5}, "turn_penalty"),
        ("som", {"eta0": 1.5}, "eta0"),
        ("som", {"sigma_min": 0.0}, "sigma_min"),
        ("som", {"heading_weight": -1.0}, "heading_weight"),
        ("bnwn", {"teammate_lookahead": 0}, "teammate_lookahead"),
        ("bnwn", {"intercept_speed": 2.0}, "intercept_speed"),
    ],
)
def test_bad_planner_parameter_names_itself(name, kwargs, key):
    with pytest.raises(ConfigError) as caught:
        make_policy(name, **kwargs)
    assert caught.value.key == key
    assert str(caught.value).startswith(f"{key}: ")
