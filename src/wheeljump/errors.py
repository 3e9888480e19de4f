"""Errors a user can cause. The CLI turns each into one line on stderr and an exit code."""

from __future__ import annotations

EXIT_INPUT = 2  # usage and input errors (bad height, bad spec, bad file)
EXIT_FAILED = 3  # the job ran but failed (e.g. the robot fell where it must not)


class InputError(ValueError):
    """Something the user gave is invalid; the message says what and what would be valid."""

    exit_code = EXIT_INPUT
