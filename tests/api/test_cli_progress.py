"""The CLI's progress bar (tqdm): drawn only when asked or on a terminal, closed at the end."""

from __future__ import annotations

from damperopt.api.cli.progress import ProgressBar, progress_bar


def test_bar_draws_counts_and_closes(capsys):
    bar = ProgressBar(True, desc="job")
    for i in range(11):
        bar(i, 10, f"step {i}")
    err = capsys.readouterr().err
    assert "job" in err and "10/10" in err and "100%" in err
    assert bar._bar is None  # closed when done reached total


def test_bar_follows_a_changing_total(capsys):
    bar = ProgressBar(True)
    bar(1, 4)
    bar(2, 8)
    bar.close()
    assert "2/8" in capsys.readouterr().err


def test_no_bar_when_disabled_or_not_a_terminal(capsys):
    ProgressBar(False)(1, 2, "x")
    ProgressBar()(1, 2, "x")  # pytest's stderr is not a terminal
    with progress_bar("job", 3) as p:
        assert p is None
    with progress_bar("job", 3, quiet=True) as p:
        assert p is None
    assert capsys.readouterr().err == ""
