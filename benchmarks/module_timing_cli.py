"""The command line shared by the benchmarks that emit modules and time them side by side
(``emit FOLDER``, ``time FOLDER [...]``): ``tree_dfd_speed.py`` and
``contact_derivative_speed.py``."""
from __future__ import annotations

import argparse
from pathlib import Path


def emit_and_time_parser(document: str):
    """(parser, subparsers) with ``emit FOLDER`` and ``time FOLDERS... [--runs N]
    [--iterations N] [--batch STATES]``; a script adds its own subcommands to the
    second."""
    parser = argparse.ArgumentParser(description=document.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    emitting = commands.add_parser("emit")
    emitting.add_argument("folder", type=Path)
    timing = commands.add_parser("time")
    timing.add_argument("folders", nargs="+", type=Path)
    timing.add_argument("--runs", type=int, default=15)
    timing.add_argument("--iterations", type=int, default=400)
    timing.add_argument("--batch", type=int, default=256,
                        help="states per blocked call (symdyn bench's)")
    return parser, commands
