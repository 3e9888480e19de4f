"""The ``wheeljump`` command line: thin; parses, calls the library, prints.

Exit codes: 0 ok; 2 bad usage or input (one line on stderr); 3 the job ran
but failed (e.g. the robot fell); 130 interrupted.

The group and the error mapping are here; each command group is a module of its own
(``_robot``, ``_jump``, ``_outputs``, ``_library``, ``_optimize``, ``_replay``) over the
helpers they share (``_common``).
"""

from __future__ import annotations

import sys

import click

from wheeljump.cli._common import console
from wheeljump.cli._jump import jump, stand
from wheeljump.cli._library import library_build, library_check, library_group
from wheeljump.cli._optimize import optimize
from wheeljump.cli._outputs import RENDER_SUFFIXES, plot, plot_trajectory, render
from wheeljump.cli._replay import reproduce, robustness
from wheeljump.cli._robot import robot, robot_export, robot_show
from wheeljump.errors import EXIT_INPUT, InputError

__all__ = [
    "RENDER_SUFFIXES",
    "cli",
    "console",
    "jump",
    "library_build",
    "library_check",
    "library_group",
    "main",
    "optimize",
    "plot",
    "plot_trajectory",
    "render",
    "reproduce",
    "robot",
    "robot_export",
    "robot_show",
    "robustness",
    "stand",
]


@click.group()
@click.version_option(package_name="wheeljump")
def cli() -> None:
    """Make a wheeled-bipedal robot jump to exactly the height asked."""


for _command in (jump, library_group, optimize, plot, render, reproduce, robot, robustness, stand):
    cli.add_command(_command)


def _usage_line(e: click.ClickException) -> str:
    """Click's message in one line, with the option's help and where to read more."""
    msg = " ".join(e.format_message().split())
    param = getattr(e, "param", None)
    if param is not None and getattr(param, "help", None) and param.opts:
        text = " ".join(param.help.split())
        msg = f"{msg.rstrip('.')}; {param.opts[0]}: {text[0].lower()}{text[1:]}"
    ctx = getattr(e, "ctx", None)
    if ctx is not None:
        path = ctx.command_path
    else:  # click's parser raises some errors without a context: follow the words typed
        cmd: click.Command = cli
        words = ["wheeljump"]
        for word in sys.argv[1:]:
            if not isinstance(cmd, click.Group) or word not in cmd.commands:
                break
            cmd = cmd.commands[word]
            words.append(word)
        path = " ".join(words)
    return f"{msg.rstrip('.')} (see '{path} --help')"


_NO_ARGS = getattr(click.exceptions, "NoArgsIsHelpError", ())  # click >= 8.2


def main() -> None:
    """Entry point: every user error becomes one line on stderr and a non-zero exit."""
    try:
        cli.main(prog_name="wheeljump", standalone_mode=False)
    except InputError as e:
        click.echo(f"error: {e}", err=True)
        sys.exit(e.exit_code)
    except click.exceptions.Abort:
        click.echo("interrupted", err=True)
        sys.exit(130)
    except _NO_ARGS as e:  # `wheeljump` or `wheeljump robot` alone: the help, as asked
        click.echo(e.ctx.get_help())
        sys.exit(0)
    except click.ClickException as e:
        click.echo(f"error: {_usage_line(e)}", err=True)
        sys.exit(EXIT_INPUT)
    except KeyboardInterrupt:
        click.echo("interrupted", err=True)
        sys.exit(130)
