"""What ``auv-capture run`` leaves on stdout and stderr: the progress bar only on a terminal, pictures named."""

from __future__ import annotations

import io
import sys

import pytest

from auv_capture_env.cli import main as cli_main

SHORT = ["--scenario", "paper_no_current", "--set", "max_steps=5", "--policy", "greedy", "--episodes", "3"]


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_no_progress_bar_when_stderr_is_not_a_terminal(capsys):
    assert cli_main(["run", *SHORT]) == 0
    out, err = capsys.readouterr()
    assert "episode/s" not in err and "%|" not in err and "\r" not in err
    assert out.splitlines()[0].startswith("scenario paper_no_current, policy greedy, 3 episode(s)")


def test_progress_bar_on_a_terminal_is_cleared_before_the_table(monkeypatch, capsys):
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert cli_main(["run", *SHORT]) == 0
    drawn = terminal.getvalue()
    assert "episode" in drawn  # the bar was drawn on the terminal ...
    assert drawn.rstrip(" ").endswith("\r")  # ... and its line cleared (leave=False) before the table
    assert "success rate" in capsys.readouterr().out


def test_plot_writes_the_figure_and_the_grid_series(tmp_path, capsys):
    """``--plot episode.png`` with ``bnwn`` also writes ``episode_grid.png`` (the dynamic grid over time)."""
    pytest.importorskip("matplotlib")
    plot = tmp_path / "episode.png"
    args = ["run", "--scenario", "paper_no_current", "--set", "max_steps=10", "--policy", "bnwn", "--plot", str(plot)]
    assert cli_main(args) == 0
    assert plot.is_file() and (tmp_path / "episode_grid.png").is_file()
    err = capsys.readouterr().err
    assert f"wrote {plot}" in err and "episode_grid.png" in err
