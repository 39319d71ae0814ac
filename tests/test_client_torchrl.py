"""TorchRL's ``PettingZooWrapper`` drives ``auv_capture_v1`` unmodified (issue 15's client matrix).

``check_env_specs`` and a 300-step rollout across resets, with ``use_mask`` on
and off, on the default config, on ``paper_dynamic_current`` and with 6 AUVs
for 4 capture points under ``done_on_any=False`` (there collided AUVs leave
while the others go on, and TorchRL still sends an action for every agent).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("torchrl")

from torchrl.envs.libs.pettingzoo import PettingZooWrapper  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

from auv_capture_env import auv_capture_v1  # noqa: E402
from auv_capture_env.env.infos import INFO_KEYS, REWARD_PARTS  # noqa: E402

pytestmark = [
    pytest.mark.torchrl,
    # TorchRL says it is tested with PettingZoo 1.24.3 only; the warning is not a failure.
    pytest.mark.filterwarnings("ignore:PettingZoo in TorchRL is tested:UserWarning"),
]

STEPS = 300

CASES = [
    pytest.param({}, False, None, id="default-nomask"),
    pytest.param({}, True, None, id="default-mask"),
    pytest.param({"scenario": "paper_dynamic_current"}, False, None, id="dynamic_current-nomask"),
    pytest.param({"scenario": "paper_dynamic_current"}, True, None, id="dynamic_current-mask"),
    pytest.param({"auv": {"count": 6}}, True, False, id="6auv-mask-done_on_all"),
    # BenchMARL's default: no mask, so a world resets at its first collision.
    pytest.param({"auv": {"count": 6}}, False, None, id="6auv-nomask-done_on_any"),
    pytest.param({"action_mode": "discrete"}, True, None, id="discrete-mask"),
]


def make_env(kwargs: dict[str, Any], use_mask: bool, done_on_any: bool | None, seed: int = 0) -> PettingZooWrapper:
    return PettingZooWrapper(
        env=auv_capture_v1.parallel_env(**kwargs), use_mask=use_mask, done_on_any=done_on_any, seed=seed
    )


def rollout(env: PettingZooWrapper, steps: int = STEPS, seed: int = 0) -> Any:
    torch.manual_seed(seed)  # the random actions of rollout() come from torch's generator
    return env.rollout(steps, break_when_any_done=False)


@pytest.mark.parametrize(("kwargs", "use_mask", "done_on_any"), CASES)
def test_check_env_specs_and_rollout_across_resets(
    kwargs: dict[str, Any], use_mask: bool, done_on_any: bool | None
) -> None:
    env = make_env(kwargs, use_mask, done_on_any)
    n = env._env.config.auv.count  # the wrapped AUVCaptureEnv
    assert env.group_map == {"auv": [f"auv_{i}" for i in range(n)]}
    check_env_specs(env, seed=0)

    td = rollout(env)
    assert td.batch_size == torch.Size([STEPS])
    nxt = td["next"]
    episodes = int(nxt["done"].sum())
    assert episodes >= 2, "300 random steps should run through several resets"

    group = nxt["auv"]
    assert set(group["info"].keys()) == set(INFO_KEYS)
    assert group["info", "reward_parts"].shape == (STEPS, n, len(REWARD_PARTS))
    assert group["observation"].shape[:2] == (STEPS, n)
    assert torch.isfinite(group["reward"]).all()
    assert torch.isfinite(group["observation"]).all()
    # Every observation TorchRL wrote (zeros for departed agents included) lies in the env's Box;
    # check_env_specs checks only a short rollout.
    space = env._env.observation_space("auv_0")
    low, high = torch.as_tensor(space.low), torch.as_tensor(space.high)
    assert ((group["observation"] >= low) & (group["observation"] <= high)).all()
    collisions = int(group["info", "collided"].sum())
    assert collisions >= 1
    if use_mask:
        mask = group["mask"]
        assert mask.dtype == torch.bool
        # The mask is "in env.agents after the step": an agent that leaves gets its last reward
        # (the collision penalty) in the step it leaves, and zeros from TorchRL's template after.
        done = nxt["done"].squeeze(-1)
        gone = ~mask[:-1] & ~done[:-1, None]
        assert (group["reward"][1:][gone] == 0).all()
        if kwargs.get("auv"):
            assert int(gone.sum()) > 0


def test_six_auvs_agents_leave_while_others_go_on() -> None:
    """With 6 AUVs for 4 points and done_on_any=False, collided AUVs leave and the episode continues.

    TorchRL sends an action for every agent, departed ones included: the env ignores those
    (before v1 this raised InvalidActionError at the first collision).
    """
    env = make_env({"auv": {"count": 6}}, use_mask=True, done_on_any=False)
    td = rollout(env)
    nxt = td["next"]
    mask = nxt["auv", "mask"]  # (T, 6): in env.agents after the step
    done = nxt["done"].squeeze(-1)
    partial = mask.any(-1) & ~mask.all(-1) & ~done
    assert int(partial.sum()) >= 5, "some steps should go on with fewer than 6 live AUVs"
    # TorchRL's actions for the departed agents were sent (the action tensor is full) and ignored.
    assert td["auv", "action"].shape == (STEPS, 6, 2)
    # An agent that left stays out until the episode ends.
    left = ~mask[:-1] & ~done[:-1, None]
    assert (~mask[1:][left]).all()
    # Each episode ends at truncation, at success, or once fewer AUVs remain than the 4 points.
    collided = nxt["auv", "info", "collided"].squeeze(-1).bool()
    success = nxt["auv", "info", "reward_parts"][..., REWARD_PARTS.index("success")] > 0
    truncated = nxt["truncated"].squeeze(-1)
    start, ends = 0, torch.nonzero(done).flatten().tolist()
    assert len(ends) >= 2
    for end in ends:
        lost = int(collided[start : end + 1].sum())
        assert bool(truncated[end]) or bool(success[end].any()) or lost >= 3, (start, end, lost)
        assert lost <= 6
        start = end + 1


def test_rollout_is_deterministic() -> None:
    """The same seeds give the same TorchRL rollout, across resets."""
    a = rollout(make_env({"auv": {"count": 6}}, True, False, seed=3), steps=120, seed=1)
    b = rollout(make_env({"auv": {"count": 6}}, True, False, seed=3), steps=120, seed=1)
    for key in [("next", "auv", "observation"), ("next", "auv", "reward"), ("next", "auv", "mask"), ("next", "done")]:
        np.testing.assert_array_equal(a[key].numpy(), b[key].numpy())
