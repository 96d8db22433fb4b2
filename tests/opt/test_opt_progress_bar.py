import pytest

from omffd.opt.progress_bar import ProgressBar


def test_bar_counts_from_the_initial_evaluations_and_writes_label_and_postfix(capsys):
    with ProgressBar(10, initial=4, label="fine", mode="always") as bar:
        bar.update(2, "best CD=0.0281")
    err = capsys.readouterr().err
    assert bar.enabled and bar.n == 6
    assert "fine" in err and "6/10" in err and "best CD=0.0281" in err


def test_bar_is_silent_when_not_a_terminal_or_disabled(capsys):
    for mode in (True, False):
        with ProgressBar(5, mode=mode) as bar:
            bar.update(1)
        assert not bar.enabled and bar.n == 1
    assert capsys.readouterr().err == ""


def test_bar_rejects_an_unknown_mode():
    with pytest.raises(ValueError, match="`mode` must be True, False or 'always', got 'auto'"):
        ProgressBar(5, mode="auto")
