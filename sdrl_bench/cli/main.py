"""The ``sdrl-bench`` entry point: builds only the requested command's parser, then calls it.

A library error (bad spec, unknown name, malformed results file) becomes one red line and
exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence
from typing import Any

# Headless rendering (``eval --video``): choose the GL backend before MuJoCo is imported.
os.environ.setdefault("MUJOCO_GL", "egl")

from sdrl_bench.cli.commands import COMMANDS
from sdrl_bench.cli.console import console

DESCRIPTION = """\
sdrl-bench: a constrained-RL benchmark for safe robot manipulation (UR5e grasp tasks
with a named cost vector, scored by the paper's safety metrics).

First steps (times on a 2-core machine):
  1. sdrl-bench tasks                         the tasks, ids and safety limits (instant)
  2. sdrl-bench rollout --task grasp          a scripted grasp and its costs (seconds)
  3. sdrl-bench run --algo tqc --config smoke a 1000-step training run and its score (~2 min)
  4. sdrl-bench run --algo tqc --task grasp   an official 100k-step run (13-100 min;
                                              Ctrl-C checkpoints, --resume continues)
  5. sdrl-bench score runs/                   the paper's tables for finished runs
  6. sdrl-bench submit runs/ --dry-run        check results against the leaderboard's rules

Commands marked [research] reproduce the project's own calibration and probes.

'sdrl-bench COMMAND --help' explains each command and shows its defaults."""


class _ShowDefaults(argparse.HelpFormatter):
    """Appends ``(default: X)`` to an option's help when X says something (not None, False
    or an empty list) and the help does not already give it."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        quiet = default is None or default is False or default == [] or default == argparse.SUPPRESS
        if quiet or "(default" in text:
            return text
        if action.option_strings or action.nargs in (argparse.OPTIONAL, argparse.ZERO_OR_MORE):
            return f"{text} (default: %(default)s)"
        return text


class _CommandParser(argparse.ArgumentParser):
    """A subcommand's parser: its ``--help`` shows each option's default."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", _ShowDefaults)
        super().__init__(*args, **kwargs)


def _requested_command(argv: Sequence[str]) -> str | None:
    """The subcommand named on the command line (the first word that is not an option)."""
    for word in argv:
        if not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The parser, with full parsers only for the requested command's module (every module's
    when ``argv`` names none: tests and docs); the other commands are listed by name and help."""
    parser = argparse.ArgumentParser(
        prog="sdrl-bench",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=_CommandParser
    )
    command = _requested_command(argv)
    modules = (
        [COMMANDS[command][0]] if command else list(dict.fromkeys(m for m, _ in COMMANDS.values()))
    )
    if command is None and any(a in ("-h", "--help") for a in argv):
        modules = []  # the overview needs no module
    for module in modules:
        importlib.import_module(f"sdrl_bench.cli.{module}").add_parsers(sub)
    built = set(sub.choices)
    for name, (_, help_text) in COMMANDS.items():
        if name not in built:
            sub.add_parser(name, help=help_text)
    # ``--help`` lists commands in table order whichever module built them.
    sub._choices_actions.sort(key=lambda action: list(COMMANDS).index(action.dest))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    words = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(words).parse_args(words)
    from sdrl_bench.config.loading import SpecError

    try:
        args.func(args)
    except KeyboardInterrupt:
        # A second Ctrl-C during training, or one outside it: stop now, no traceback.
        console.print(
            "[bold red]aborted[/] (Ctrl-C); nothing was written after the last checkpoint"
        )
        return 130
    except (SpecError, ValueError, FileNotFoundError, FileExistsError, ConnectionError) as err:
        # ResultsError and unknown-name errors are ValueErrors: one clear line, exit 2.
        console.print(f"[bold red]error:[/] {err}", highlight=False)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
