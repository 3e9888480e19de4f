"""Errors a user can cause. The CLI turns each into one line on stderr and an exit code."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import ClassVar

EXIT_INPUT = 2  # usage and input errors (bad height, bad spec, bad file)
EXIT_FAILED = 3  # the job ran but failed (e.g. the robot fell where it must not)


class InputError(ValueError):
    """Something the user gave is invalid; the message says what and what would be valid."""

    exit_code = EXIT_INPUT


Spelling = Callable[[str, "str | None"], str]  # (name, value) -> how a message writes them


def python_spelling(name: str, value: str | None = None) -> str:
    """How a Python caller's messages name an argument: ``name`` or ``name=value``."""
    return name if value is None else f"{name}={value}"


class SpelledError(InputError):
    """An input error whose message names the caller's arguments.

    The message is built from a function of how to spell an argument: Python's names
    (``plan_file``, ``method=botp``; :attr:`python_names` for what is not one argument), or
    another caller's (a command line's options) with :meth:`spelled`.
    """

    python_names: ClassVar[Mapping[str, str]] = {}

    def __init__(self, build: Callable[[Spelling], str]) -> None:
        self._build = build
        names = self.python_names

        def spell(name: str, value: str | None = None) -> str:
            return python_spelling(names.get(name, name), value)

        super().__init__(build(spell))

    def spelled(self, names: Mapping[str, str]) -> str:
        """The message with each argument named by ``names`` (argument -> option), as
        ``--option value``."""

        def spell(name: str, value: str | None = None) -> str:
            flag = names.get(name, name)
            return flag if value is None else f"{flag} {value}"

        return self._build(spell)
