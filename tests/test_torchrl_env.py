"""``AUVCaptureTorchRLEnv``: TorchRL's own spec check, the vector env's episodes, TorchRL's partial resets."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import STOCHASTIC, merge

torch = pytest.importorskip("torch")
pytest.importorskip("torchrl")

from torchrl.envs.utils import check_env_specs  # noqa: E402

from auv_capture_env.rl.torchrl_env import GROUP, AUVCaptureTorchRLEnv  # noqa: E402
from auv_capture_env.vector import AUVCaptureVectorEnv  # noqa: E402

SHORT = merge(STOCHASTIC, {"max_steps": 12})


@pytest.mark.parametrize("sections", [{}, {"action_mode": "discrete"}, {"auv": {"count": 6}}])
def test_torchrls_check_env_specs_passes(sections):
    env = AUVCaptureTorchRLEnv(4, seed=0, return_state=True, **merge(SHORT, sections))
    check_env_specs(env)
    assert env.batch_size == (4,) and env.group_map == {GROUP: env.vector_env.possible_agents}
    assert env.full_done_spec["done"].shape == (4, 1)


def test_a_rollout_runs_the_vector_envs_episodes_with_torchrls_resets():
    b = 3
    env = AUVCaptureTorchRLEnv(b, seed=5, **SHORT)
    venv = AUVCaptureVectorEnv(b, **SHORT)  # same_step: obs is the next episode's first, final_observation the last
    obs, _ = venv.reset(seed=5)
    gen = torch.Generator().manual_seed(0)
    actions = [torch.rand(b, venv.num_agents, 2, generator=gen) * 2 - 1 for _ in range(40)]
    steps = iter(actions)
    rollout = env.rollout(40, policy=lambda td: td.set((GROUP, "action"), next(steps)), break_when_any_done=False)
    assert rollout.shape == (b, 40)
    ended = 0
    for t, action in enumerate(actions):
        np.testing.assert_array_equal(rollout[GROUP, "observation"][:, t].numpy(), obs)
        obs, rewards, _, _, infos = venv.step(action.numpy())
        done = infos["episode_done"]
        last = np.where(done[:, None, None], infos["final_observation"], obs)
        np.testing.assert_array_equal(rollout["next", GROUP, "observation"][:, t].numpy(), last)
        np.testing.assert_array_equal(rollout["next", GROUP, "reward"][:, t, :, 0].numpy(), rewards)
        np.testing.assert_array_equal(rollout["next", "done"][:, t, 0].numpy(), done)
        np.testing.assert_array_equal(rollout["next", "truncated"][:, t, 0].numpy(), infos["episode_truncated"])
        alive = np.where(done[:, None], infos["active"] & ~infos["collided"], infos["alive"])  # at the episode's end
        np.testing.assert_array_equal(rollout["next", GROUP, "mask"][:, t].numpy(), alive)
        going = ~done  # (an ended world's state is its last one here, the next episode's first there)
        np.testing.assert_array_equal(rollout["next", "state"][:, t].numpy()[going], venv.state()[going])
        ended += int(done.sum())
    assert ended >= 6  # several episodes ended and were restarted by TorchRL's reset


def test_a_partial_reset_restarts_only_the_masked_worlds():
    env = AUVCaptureTorchRLEnv(4, seed=1, **SHORT)
    first = env.reset()
    env.rand_step(first)
    mask = torch.tensor([[True], [False], [False], [True]])
    out = env.reset(first.empty().set("_reset", mask))
    seeds = env.vector_env.restart_worlds([])[1]["episode_seed"]
    np.testing.assert_array_equal(seeds, [1 + 4, 2, 3, 4 + 4])  # the masked worlds run their next episodes
    assert not out["done"].any()
    with pytest.raises(IndexError):
        env.vector_env.restart_worlds([4])


def test_observations_are_the_vector_envs_arrays_not_copies():
    env = AUVCaptureTorchRLEnv(2, seed=0, **SHORT)
    td = env.reset()
    assert td[GROUP, "observation"].dtype == torch.float32 and td[GROUP, "observation"].is_contiguous()
    out = env.rand_step(td)
    obs = out["next", GROUP, "observation"]
    assert obs.untyped_storage().data_ptr() == obs.numpy().ctypes.data  # a view of numpy's buffer


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="next_step"):
        AUVCaptureTorchRLEnv(vector_env=AUVCaptureVectorEnv(2))
    with pytest.raises(ValueError, match="either"):
        AUVCaptureTorchRLEnv(vector_env=AUVCaptureVectorEnv(2, autoreset_mode="next_step"), max_steps=5)
    with pytest.raises(ValueError, match="grid"):
        AUVCaptureTorchRLEnv(2, grid={"enabled": True})
