"""The README as a front door: short, its links and sections exist, its spaces table is the env's."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from auv_capture_env import auv_capture_v1

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
_LINK = re.compile(r"\]\(([^)\s]+)\)")


def _anchors(markdown: str) -> set[str]:
    """GitHub's (and MyST's) anchors of a page's headings: lower case, punctuation dropped, spaces as dashes."""
    out = set()
    for line in markdown.splitlines():
        m = re.match(r"^#{1,6}\s+(.*)$", line)
        if m:
            text = re.sub(r"[^\w\- ]", "", m.group(1).strip().lower())
            out.add(text.replace(" ", "-"))
    return out


def test_readme_is_at_most_about_8000_characters():
    assert len(README) <= 8000


def test_every_local_link_and_section_exists():
    for target in _LINK.findall(README):
        if target.startswith(("http://", "https://")):
            continue
        path, _, anchor = target.partition("#")
        file = ROOT / path
        assert file.exists(), f"README links to a missing {path}"
        if anchor:
            assert anchor in _anchors(file.read_text(encoding="utf-8")), f"{path} has no section #{anchor}"


def test_spaces_and_libraries_come_right_after_the_example():
    order = [README.index(h) for h in ("## Example", "## Spaces", "## Training libraries", "## Results")]
    assert order == sorted(order)
    libraries = README[order[2] : order[3]]
    for name in ("Stable-Baselines3", "SuperSuit", "TorchRL", "BenchMARL", "RLlib", "AgileRL", "RL Baselines3 Zoo"):
        assert f"**{name}**" in libraries, name


def test_the_spaces_table_is_the_envs():
    env = auv_capture_v1.parallel_env()
    obs, act = env.observation_space("auv_0"), env.action_space("auv_0")
    n, beams = env.config.auv.count, env.config.sensors.num_beams
    assert obs.shape == (20 + 3 * (n - 1) + beams,) == (38,) and obs.dtype == np.float32
    assert f"Box(low, high, ({obs.shape[0]},), float32)" in README
    assert act.shape == (2,) and float(act.low.min()) == -1.0 and float(act.high.max()) == 1.0
    assert "`Box(-1, 1, (2,), float32)`" in README
    assert auv_capture_v1.parallel_env(action_mode="discrete").action_space("auv_0").n == 15
    grid = auv_capture_v1.parallel_env(grid={"enabled": True}).observation_space("auv_0")["grid"]
    assert f"`{grid.shape}`".replace(" ", "") in README.replace(" ", "")


def test_the_plot_files_of_the_first_command_are_ignored_by_git():
    ignored = (ROOT / ".gitignore").read_text(encoding="utf-8").split()
    assert "--plot episode.png" in README and "episode_grid.png" in README
    assert {"episode.png", "episode_grid.png"} <= set(ignored)
