"""The status line of long work: on a terminal only, after its delay, erased at the end."""

from __future__ import annotations

import io
import time

from halfcar.status import Status, step


class Terminal(io.StringIO):
    """A stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


def test_a_terminal_sees_the_step_and_the_time_then_a_clean_line() -> None:
    stream = Terminal()
    with Status("halfcar test", stream, delay=0.0, interval=0.01):
        step("drawing the figures")
        time.sleep(0.2)
    text = stream.getvalue()
    assert "\rhalfcar test: drawing the figures (0 s)" in text
    last = text.rsplit("\r", 2)
    assert last[-1] == "" and last[-2].strip() == ""  # erased: spaces, then back to column 0


def test_quick_work_shows_nothing() -> None:
    stream = Terminal()
    with Status("halfcar test", stream, delay=5.0):
        step("a moment")
    assert stream.getvalue() == ""


def test_a_pipe_or_a_file_gets_nothing() -> None:
    stream = io.StringIO()  # not a terminal
    with Status("halfcar test", stream, delay=0.0, interval=0.01):
        step("drawing the figures")
        time.sleep(0.05)
    assert stream.getvalue() == ""


def test_a_step_without_a_status_is_a_no_op() -> None:
    step("nothing is listening")
