"""Command line: ``sepcasadi <command> PROBLEM [--out DIR] [--set KEY=VALUE ...]``.

Each command maps to a study (``run(problem, options, progress) -> result``),
its report (``write(result, folder) -> summary entries``) and its console
lines (``console(result) -> list[str]``); modules are imported on use, so a
command's dependencies load only when it runs. The results folder is written
all at once (:func:`sepcasadi.report.writer.results_folder`): nothing
half-written on failure or Ctrl-C.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import textwrap
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NoReturn

from sepcasadi.commands import COMMANDS, Command
from sepcasadi.errors import CompileError, NumericalFailure, ProblemError
from sepcasadi.problem.aero import strapons_reading
from sepcasadi.problem.loader import load_problem, parse_yaml
from sepcasadi.problem.schema import Problem
from sepcasadi.report.console import clearance_lines, verdict, warning_lines
from sepcasadi.report.progress import CancellableProgress, terminal_progress
from sepcasadi.report.writer import results_folder, write_json
from sepcasadi.runtime.progress import Progress
from sepcasadi.version import __version__

EXIT_OK = 0
EXIT_NUMERICS = 1
EXIT_INPUT = 2
EXIT_INTERRUPTED = 130

EXIT_STATUSES = """\
exit status:
  0    success (a collision is a result: "collision": true in summary.json)
  1    numerical failure (named on stderr; results folder left as it was), or a
       design whose requirements the bounds cannot meet (written, feasible: false)
  2    bad input (one line naming the file, the key and the problem; nothing written)
  130  interrupted (Ctrl-C; results folder left as it was, except that
       monte-carlo writes the samples finished, marked partial)"""

COMMON = """\
Every command writes DIR/summary.json (command, problem, version, elapsed_s,
overrides, collision, min_clearance_m, bodies: per strap-on collision,
min_clearance_m, t_min_clearance_s, ...), replacing the folder's previous
contents only once the run has succeeded."""


def _escape(text: str) -> str:
    """Help strings are %-formatted by argparse."""
    return text.replace("%", "%%")


class _Parser(argparse.ArgumentParser):
    """argparse with bad usage reported in one line (exit 2), like every bad input."""

    def error(self, message: str) -> NoReturn:
        """Print ``prog: error: message (see prog --help)`` and exit 2."""
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _parser() -> argparse.ArgumentParser:
    raw = argparse.RawDescriptionHelpFormatter
    parser = _Parser(
        prog="sepcasadi", formatter_class=raw, epilog=EXIT_STATUSES,
        description="Strap-on booster separation: one subcommand per study, reading a\n"
                    "problem file (YAML) and writing a results folder.\n\n" + COMMON)
    parser.add_argument("--version", action="version", version=f"sepcasadi {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, cmd in COMMANDS.items():
        p = sub.add_parser(name, help=_escape(cmd.help), formatter_class=raw,
                           description=_wrap(cmd.writes), epilog=EXIT_STATUSES)
        p.add_argument("problem", type=Path, help="YAML problem file")
        p.add_argument("--out", type=Path, default=None, metavar="DIR",
                       help="results folder (default: results/<problem name>/<command>)")
        p.add_argument("--set", dest="overrides", action="append", default=None,
                       metavar="KEY=VALUE",
                       help="override a problem-file entry by dotted path, list items by "
                            "index (repeatable; recorded in summary.json)")
        p.add_argument("--quiet", action="store_true",
                       help="no progress bars and no summary on the console (errors still)")
        if name == "monte-carlo":
            _monte_carlo_arguments(p)
        if name == "design":
            p.add_argument("--trade-curve", action="store_true",
                           help="also solve the trade curve of design.trade_margins_m "
                                "(least energy at each margin; several times the design's "
                                "own time)")
        if name == "worst-case":
            p.add_argument("--strapon", default=None, metavar="NAME",
                           help="minimise this strap-on's clearance only (default: all)")
            p.add_argument("--no-margin", action="store_true",
                           help="skip the robustness margin (the slow part)")
            p.add_argument("--objective", default="min_clearance_m",
                           choices=("min_clearance_m", "clearance_at_clear_m", "window"),
                           help="what is minimised: the hazard metric (default), the "
                                "clearance when clear, or the minimum over analysis.window")
    return parser


def _monte_carlo_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("-n", type=int, default=None, metavar="N",
                   help="number of samples (default: dispersions.n)")
    p.add_argument("--seed", type=int, default=None, metavar="S",
                   help="random seed (default: dispersions.seed)")
    p.add_argument("--workers", type=int, default=1, metavar="W",
                   help="local workers: up to the machine's cores, threads of this "
                        "process (rk4 backend); more, or another backend, a Dask "
                        "LocalCluster of processes")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of a running Dask scheduler to send the samples to")
    p.add_argument("--method", choices=("importance", "subset"), default="importance",
                   help="rare-event estimator when plain sampling sees fewer than 30 "
                        "failures: importance sampling around the FORM design points "
                        "(default) or subset simulation")


def _wrap(text: str, width: int = 78) -> str:
    return textwrap.fill(text, width)


def _load(spec: str) -> Callable[..., Any]:
    module, _, func = spec.partition(":")
    return getattr(importlib.import_module(module), func)


def overrides_applied(items: Sequence[str]) -> dict[str, Any]:
    """The ``--set`` items as key -> value (parsed as the loader parses them; last wins)."""
    out: dict[str, Any] = {}
    for item in items:
        key, _, text = item.partition("=")
        out[key] = parse_yaml(text)
    return out


def _execute(cmd: Command, problem: Problem, args: argparse.Namespace, folder: Path,
             progress: Progress) -> tuple[dict[str, Any], list[str] | None]:
    """Run the study and its report into ``folder``; the summary entries and console lines.

    A command without a report of its own (``codegen``) is a ``run_cli(problem,
    args, folder) -> summary entries`` that writes its files itself.
    """
    if cmd.write is not None and cmd.console is not None:
        options = cmd.options(problem, args) if cmd.options else None
        extra = {"source": str(args.problem)} if cmd.source else {}
        result = _load(cmd.run)(problem, options, progress, **extra)
        return _load(cmd.write)(result, folder), _load(cmd.console)(result)
    bar = progress.task(f"{args.command}: running", total=None)  # elapsed time only
    try:
        return _load(cmd.run)(problem, args, folder), None
    finally:
        bar.close()


def _fallback_console(command: str, name: str, summary: dict[str, Any]) -> list[str]:
    lines = [f"{command} {name}: {verdict(summary)}", *clearance_lines(summary)]
    if "max_rel_error" in summary:
        err = summary["max_rel_error"]
        lines.append("  generated C against the CasADi Functions: " + (
            "not checked (no C compiler)" if err is None else f"max_rel_error {err:.2e}"))
    return [*lines, *warning_lines(summary.get("warnings", []))]


@contextmanager
def interrupt_flag() -> Iterator[Callable[[], bool]]:
    """While inside, Ctrl-C raises KeyboardInterrupt as usual and is also remembered.

    Yields a function telling whether Ctrl-C was pressed, so an interrupt
    that CasADi swallowed (an integrator or IPOPT callback failing) still
    stops the run before its results folder is committed.
    """
    hit = [False]

    def handler(signum: int, frame: Any) -> None:
        hit[0] = True
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGINT, handler)
    except ValueError:  # not the main thread: leave signals alone
        yield lambda: False
        return
    try:
        yield lambda: hit[0]
    finally:
        signal.signal(signal.SIGINT, previous)


def _run(args: argparse.Namespace, start: float) -> tuple[Path, list[str], bool, str | None]:
    """Load, run, write: the results folder, the console lines, whether Ctrl-C cut it
    short, and why the written result is a failure (None: it is not).

    Errors propagate; so does Ctrl-C, except for a command that writes what
    finished (``Command.partial``).
    """
    overrides = args.overrides or ()
    problem = load_problem(args.problem, overrides)
    out = args.out or Path("results") / problem.name / args.command
    try:
        with interrupt_flag() as interrupted, results_folder(out) as staging:
            progress = CancellableProgress(terminal_progress(args.quiet), interrupted)
            entries, lines = _execute(COMMANDS[args.command], problem, args, staging,
                                      progress)
            cut = interrupted()
            if cut and not COMMANDS[args.command].partial:
                raise KeyboardInterrupt
            head = {"command": args.command, "problem": str(args.problem),
                    "version": __version__, "elapsed_s": time.perf_counter() - start,
                    "overrides": overrides_applied(overrides)}
            entries = with_reading(entries, problem)
            write_json(staging / "summary.json", {**head, **entries})
    except ProblemError as exc:
        raise ProblemError(_located(str(exc), args.problem)) from None
    if lines is None:
        lines = _fallback_console(args.command, problem.name, entries)
    failed = COMMANDS[args.command].failed
    return out, [*lines, f"-> {out}/summary.json"], cut, failed(entries) if failed else None


def with_reading(entries: dict[str, Any], problem: Problem) -> dict[str, Any]:
    """The summary entries with the aero reading in their ``definitions`` (every command)."""
    reading = strapons_reading(problem.strapons)
    return {**entries, "definitions": {**entries.get("definitions", {}),
                                       "aero_reading": reading}}


def _located(message: str, path: Path) -> str:
    """Prefix the problem file's path unless the message names it or a command-line option."""
    return message if message.startswith((str(path), "--")) else f"{path}: {message}"


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sepcasadi`` console script; returns the exit status."""
    args = _parser().parse_args(argv)
    start = time.perf_counter()
    try:
        out, lines, cut, failure = _run(args, start)
    except KeyboardInterrupt:
        print("sepcasadi: interrupted; results folder left as it was", file=sys.stderr)
        return EXIT_INTERRUPTED
    except ProblemError as exc:
        print(f"sepcasadi: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except (NumericalFailure, CompileError) as exc:
        print(f"sepcasadi: numerical failure: {exc}", file=sys.stderr)
        return EXIT_NUMERICS
    if not args.quiet:
        print("\n".join(lines))
    if cut:
        print(f"sepcasadi: interrupted; what finished is in {out}, marked partial",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    if failure is not None:
        print(f"sepcasadi: {failure}", file=sys.stderr)
        return EXIT_NUMERICS
    return EXIT_OK


if __name__ == "__main__":
    raise SystemExit(main())
