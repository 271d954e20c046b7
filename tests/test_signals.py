"""SIGTERM and SIGHUP unwind a command through its clean-up; a SIGHUP ignored (nohup) stays so."""

from __future__ import annotations

import os
import signal

import pytest

from sbl.cli.signals import Terminated, sigterm_unwinds

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGHUP"), reason="SIGHUP is POSIX")


@pytest.mark.parametrize(("signum", "status"), [(signal.SIGTERM, 143), (signal.SIGHUP, 129)])
def test_sigterm_and_sighup_raise_terminated_with_the_shells_status(
    signum: signal.Signals, status: int
) -> None:
    before = signal.getsignal(signum)
    cleaned = []
    with pytest.raises(Terminated) as caught, sigterm_unwinds():
        try:
            os.kill(os.getpid(), signum)
        finally:
            cleaned.append(True)  # the clean-up on the way out ran
    assert cleaned == [True]
    assert caught.value.status == status and caught.value.name == signum.name
    assert signal.getsignal(signum) == before  # the previous handler is back


def test_a_sighup_ignored_on_entry_stays_ignored() -> None:
    previous = signal.signal(signal.SIGHUP, signal.SIG_IGN)  # as nohup starts a command
    try:
        with sigterm_unwinds():
            os.kill(os.getpid(), signal.SIGHUP)  # nothing happens: the run goes on
            assert signal.getsignal(signal.SIGHUP) == signal.SIG_IGN
        assert signal.getsignal(signal.SIGHUP) == signal.SIG_IGN
    finally:
        signal.signal(signal.SIGHUP, previous)
