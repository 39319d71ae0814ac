"""RL Baselines3 Zoo trains ``AUVCapture-v0`` from its own command line, the env unmodified (issue 35).

``rl_zoo3`` is not one of the extras, so this is skipped where it is not
installed (as in ``.ci/run``); the command is the one of the Training page.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("rl_zoo3")

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow

HYPERPARAMS = """\
AUVCapture-v0:
  n_envs: 2
  policy: MlpPolicy
  n_timesteps: 512
  n_steps: 64
  batch_size: 64
  n_epochs: 1
  env_kwargs:
    scenario: random_easy
    max_steps: 50
"""


def test_rl_zoo_trains_and_saves_ppo(tmp_path):
    (tmp_path / "auv_ppo.yml").write_text(HYPERPARAMS, encoding="utf-8")
    command = [
        *(sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", "AUVCapture-v0"),
        *("--gym-packages", "auv_capture_env", "--conf-file", "auv_ppo.yml", "-f", "logs", "--seed", "0"),
        *("--eval-freq", "-1", "--device", "cpu"),
    ]
    path = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    done = subprocess.run(
        command,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": path},
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert (tmp_path / "logs" / "ppo" / "AUVCapture-v0_1" / "AUVCapture-v0.zip").is_file()
