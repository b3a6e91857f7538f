"""``cslam-sim`` command line. Thin: it parses, calls the library and saves.

Bad input (``ConfigError``) prints one line naming the field or file and exits 2,
without a traceback. ``run`` checks its ``--out`` before the mission, writes into a
temporary sibling ``DIR.partial-<pid>`` and renames it into place when complete, with
``run.json`` written last (``docs/outputs.md#run-folder-lifecycle``); Ctrl-C or SIGTERM
removes the temporary folder and exits 130.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import shutil
import signal
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

from cslam_sim import __version__
from cslam_sim.errors import ConfigError, OutputError

COMMAND_MODULES = ("codecs", "train_bow", "train_pca", "sweep", "report", "export", "replay", "export_bag")
"""Subcommands living in ``cslam_sim.commands.<name>`` (each has ``register(subparsers)``)."""


def _add_scenario_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario YAML file")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY.PATH=VALUE",
                   help="override any scenario leaf (repeatable), e.g. vehicles.0.dr.noise_level=0.01")
    p.add_argument("--seed", type=int, default=None, help="override the scenario seed")


class RunInterrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM reached a run. A subclass, not ``KeyboardInterrupt`` itself:
    CPython remembers a bare ``KeyboardInterrupt`` that escapes code run from a string
    (``exec`` of source text, which libraries use to build functions) and then, under
    ``python -m``, ends the process by SIGINT even after a clean exit with status 130;
    it only remembers that exact class."""


class _Interrupts:
    """The signals :func:`_signals_as_interrupt` received."""

    def __init__(self) -> None:
        self.received: list[int] = []

    def check(self) -> None:
        """Raise ``KeyboardInterrupt`` if a signal arrived whose interrupt went missing: one
        raised inside a Python callback that C code called (numba's compiler calls back
        through ctypes, which prints such an exception and carries on) never reaches the
        run."""
        if self.received:
            raise RunInterrupted


@contextlib.contextmanager
def _signals_as_interrupt() -> Iterator[_Interrupts]:
    """Turn SIGINT and SIGTERM into :class:`RunInterrupted` while a run is in progress, so
    ``kill`` cleans up the temporary folder as Ctrl-C does. An interrupt that lands inside a
    library's C code can come out as another exception (matplotlib turns it into a
    ``ValueError`` while drawing): once a signal has arrived, whatever escapes is an
    interrupt. One that lands in a callback from C can be swallowed: the caller checks the
    yielded :class:`_Interrupts` before it keeps anything."""
    interrupts = _Interrupts()
    received = interrupts.received

    def handler(signum: int, frame: object) -> None:
        received.append(signum)
        raise RunInterrupted

    try:
        previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:  # not the main thread
        yield interrupts
        return
    try:
        yield interrupts
    except BaseException as exc:
        if received and not isinstance(exc, KeyboardInterrupt):
            raise RunInterrupted from exc
        raise
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


@contextlib.contextmanager
def _signals_blocked() -> Iterator[None]:
    """Hold SIGINT/SIGTERM for the few renames that put a finished run in place."""
    sigs = {signal.SIGINT, signal.SIGTERM}
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, sigs)
    except (AttributeError, ValueError, OSError):  # pragma: no cover - platforms without it
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _save_progress(enabled: bool, steps: int) -> tuple[Callable[[str], None] | None, Callable[[], None]]:
    """A ``progress(name)`` callback showing a small "saving" bar, and a closer."""
    if not enabled:
        return None, lambda: None
    from cslam_sim.core.progress import on_terminal

    if not on_terminal():  # a log: one line per step, no bar refreshes
        return (lambda name: print(f"saving {name}", file=sys.stderr, flush=True)), lambda: None
    from tqdm import tqdm

    bar = tqdm(total=steps, desc="saving", unit="step", leave=False)
    started = [False]

    def progress(name: str) -> None:
        if started[0]:
            bar.update(1)
        started[0] = True
        bar.set_postfix_str(name, refresh=True)

    return progress, bar.close


def cmd_run(args: argparse.Namespace) -> int:
    from cslam_sim.core.allocator import release_freed_memory
    from cslam_sim.experiments.run.mission import run_scenario
    from cslam_sim.experiments.run.outputs import (
        check_output_folder,
        commit_run_folder,
        prepare_run_folder,
        run_identity,
        save_run,
        summary_lines,
    )
    from cslam_sim.scenario import load_scenario

    out = check_output_folder(args.out, args.overwrite)
    scenario = load_scenario(args.scenario, args.overrides, seed=args.seed)
    tmp = prepare_run_folder(out, args.overwrite)
    replaces = run_identity(out)  # the run --overwrite may replace (None: there is none)
    figures = scenario.outputs.figures and not args.no_figures
    finished = False
    try:
        with _signals_as_interrupt() as interrupts:
            result = run_scenario(scenario, progress=not args.quiet, store_path=tmp / "map.sqlite")
            interrupts.check()
            release_freed_memory()  # scoring's arrays are freed: the files need none of that heap
            replay = scenario.outputs.replay
            progress, close = _save_progress(not args.quiet, (7 if figures else 6) + int(replay))
            try:
                save_run(result, tmp, figures=figures, progress=progress, replay=replay)
            finally:
                close()
            with _signals_blocked():
                interrupts.check()
                finished = True
                out = commit_run_folder(tmp, out, overwrite=args.overwrite, replaces=replaces)
    except BaseException as exc:
        # a refused commit keeps the finished run in DIR.kept-<pid> (its message names it)
        if not (finished and isinstance(exc, ConfigError)):
            shutil.rmtree(tmp, ignore_errors=True)
        if isinstance(exc, OutputError):
            raise _unsaved(exc, tmp, out) from None
        raise
    if not args.quiet:
        for line in summary_lines(result):
            print(line)
        print(f"outputs in {out}/ (described in docs/outputs.md)")
    return 0


def _unsaved(exc: OutputError, tmp: Path, out: Path) -> OutputError:
    """``exc`` naming the file as the run folder's (not the deleted temporary one's), and
    saying what became of the run and of ``out``."""
    where = Path(exc.where)
    with contextlib.suppress(ValueError):
        where = where.relative_to(tmp)
    name = out / where if not where.is_absolute() else where
    before = f"{out} is as it was" if out.exists() else f"{out} was not created"
    return OutputError(str(name), f"cannot be written: {exc.message}; this run was not saved and {before}")


def cmd_validate(args: argparse.Namespace) -> int:
    from cslam_sim.experiments.run.preflight import check_before_mission
    from cslam_sim.scenario import load_scenario

    scenario = load_scenario(args.scenario, args.overrides, seed=args.seed)
    # what run rejects before its mission: the terrain and plans over it, the prior stores
    mission = check_before_mission(scenario)
    end = mission.end_time_s
    ends = "plans end" if end < scenario.duration_s else "duration_s"
    print(f"{args.scenario}: ok ({len(scenario.vehicles)} vehicles, mission ends at {end:.0f} s ({ends}), "
          f"terrain {scenario.terrain.kind}, codec {scenario.codec.kind})")
    return 0


def cmd_schema(args: argparse.Namespace) -> int:
    if args.markdown:
        from cslam_sim.commands.docgen import render_scenario_keys

        print(render_scenario_keys())
        return 0
    from cslam_sim.scenario import scenario_schema

    print(json.dumps(scenario_schema(), indent=2))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cslam-sim",
        description="Multi-AUV bathymetric collaborative SLAM over underwater acoustic networks.")
    parser.add_argument("--version", action="version", version=f"cslam-sim {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("run", help="run a scenario and write its run folder (docs/outputs.md)")
    _add_scenario_args(p)
    p.add_argument("--out", required=True, help="run folder to create (refused if it exists, see --overwrite)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing run folder as a whole (never merges the two runs)")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("validate", help="check a scenario file (exit 2 naming the bad field; docs/scenario.md)")
    _add_scenario_args(p)
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("schema", help="print the JSON Schema of scenario files (keys: docs/scenario.md)")
    p.add_argument("--markdown", action="store_true", help="print the key tables of docs/scenario.md instead")
    p.set_defaults(func=cmd_schema)

    for name in COMMAND_MODULES:
        importlib.import_module(f"cslam_sim.commands.{name}").register(sub)
    return parser


def _one_line_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                      line: str | None = None) -> str:
    """A warning as the command prints it: one line, ``warning: <message>`` (not Python's
    two lines naming the source file and quoting its code)."""
    return f"warning: {message}\n"


def main(argv: list[str] | None = None) -> int:
    import warnings

    warnings.formatwarning = _one_line_warning
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OutputError as exc:
        _close_progress_bars()
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        _close_progress_bars()
        print("interrupted", file=sys.stderr)
        return 130


def _close_progress_bars() -> None:
    """Close live progress bars, so "interrupted" starts its own line."""
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return
    bars = list(getattr(tqdm, "_instances", ()))
    for bar in bars:
        with contextlib.suppress(Exception):  # a broken bar must not hide the interruption
            bar.close()
    # a closed bar on a terminal leaves the cursor at the start of a cleared line; in a log
    # file (or after a bare "^C" echo) a newline is needed first
    if bool(bars) != sys.stderr.isatty():
        sys.stderr.write("\n")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
