"""The ``anisorotor`` command.

Subcommands live in the modules ``cmd_*.py`` of this package; each defines
``register(subparsers, common)`` and is found automatically.  Bad input of any
kind ends with one line ``anisorotor: error: ...`` on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

__all__ = ["main", "console", "UsageError", "QUIET"]


def console() -> int:
    """The ``anisorotor`` executable (and ``python -m anisorotor``): :func:`main` on the process's arguments.

    The command line writes figure files only, so its default backend is one without a display, Agg, given as
    ``MPLBACKEND`` before matplotlib loads; a ``MPLBACKEND`` the user set stays.  Where a command must first
    compile numba kernels (once after install) it says so on stderr, and where it runs a small job without
    them it has them compiled in a detached ``anisorotor warm-up`` (:mod:`anisorotor.numerics.warmup`).
    :func:`main` itself, called from Python, leaves the backend and the notice alone: the caller's.
    """
    import os

    from anisorotor.numerics.warmup import set_notice, set_policy

    os.environ.setdefault("MPLBACKEND", "Agg")
    set_notice(lambda line: print(f"anisorotor: {line}", file=sys.stderr, flush=True))
    set_policy(background=True)  # a kernel run interpreted is compiled for the next command, out of the way
    return main()


class UsageError(ValueError):
    """Bad input given on the command line."""


def _common() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a case key by its dotted path (repeatable)")
    return common


#: ``--quiet`` and ``--force``, for the subcommands that report progress (and only those: no option is parsed and
#: dropped); off a terminal progress is plain lines on stderr, every 10 s
QUIET = argparse.ArgumentParser(add_help=False)
QUIET.add_argument("--quiet", action="store_true", help="no progress bar (or, off a terminal, no progress lines)")
QUIET.add_argument("--force", action="store_true",
                   help="run even when the work is estimated (after its first seconds) to take more than 2 hours; "
                        "without it such a run stops, saying so")


class _Once(argparse._StoreAction):
    """An option that takes one value: given twice, it is refused (argparse keeps the last one silently)."""

    def __call__(self, parser, namespace, values, option_string=None):
        given = getattr(parser, "_given", None)
        if given is not None:
            if self.dest in given:
                parser.error(f"{option_string}: given twice ({given[self.dest]!r} and {values!r}); give it once")
            given[self.dest] = values
        super().__call__(parser, namespace, values, option_string)


class OneLineParser(argparse.ArgumentParser):
    """argparse with usage errors as one line (and exit status 2), like every other error here, and an option
    of one value refused when it is given twice.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.register("action", "store", _Once)
        self.register("action", None, _Once)

    def parse_known_args(self, args=None, namespace=None):
        self._given: dict = {}
        return super().parse_known_args(args, namespace)

    def error(self, message):
        self.exit(2, f"anisorotor: error: {self.prog.removeprefix('anisorotor ')}: {message} "
                     f"(see '{self.prog} --help')\n")


#: what happens to outputs that exist, in the --help of every subcommand that writes one (docs/user-guide.md)
OUTPUTS = ("Outputs: a file that exists (--out, --plot) is overwritten; a folder that does not is made (reproduce "
           "--out), and the files written into one that does are overwritten, the others left; a path that is a "
           "folder where a file is due, or a file where a folder is due, is refused, as is a place that cannot be "
           "written, before any work. A sweep writes into an existing --store only with --resume.")


#: every subcommand: the module that registers it and its line in ``anisorotor --help``, so that a command
#: imports its own module only (``--help``, ``--version`` and ``modal`` load no compiled kernels);
#: ``tests/test_cli_errors.py`` checks the table against what the modules register
COMMANDS: dict[str, tuple[str, str]] = {
    "floquet": ("cmd_floquet", "Floquet multipliers of a (periodic) rotor at one speed"),
    "import-ross": ("cmd_import_ross", "write a rotor saved by ROSS (Rotor.save, .toml) as an anisorotor case"),
    "cases": ("cmd_model", "list the built-in cases"),
    "show": ("cmd_model", "print a built-in case (or a file) as TOML"),
    "check": ("cmd_model", "validate a case and print a summary"),
    "modal": ("cmd_model", "natural frequencies, eigenvalues and whirl at a speed"),
    "stability": ("cmd_model", "unstable speed intervals in a range"),
    "campbell": ("cmd_model", "Campbell diagram over a speed range"),
    "chart": ("cmd_model", "stability chart: a case key against speed"),
    "reproduce": ("cmd_report", "recompute the seed's tables and figures into DIR/index.html"),
    "draw": ("cmd_report", "sketch of the rotor: elements, orientations, disks, bearings"),
    "response": ("cmd_response", "periodic steady state of the disks (unbalance, gravity): harmonics in z and y"),
    "orbit-branch": ("cmd_response", "nonlinear periodic orbits over speed (stator contacts): harmonic balance "
                                     "through the folds, Floquet stability of each"),
    "serve": ("cmd_serve", "a local web app: the case on screen, every analysis a click away"),
    "simulate": ("cmd_simulate", "forced response in time (constant speed, run-up, torque)"),
    "spectral-map": ("cmd_simulate", "steady-state spectra over a speed range (waterfall)"),
    "spectrogram": ("cmd_simulate", "spectrogram of a run-up at constant acceleration"),
    "orbit": ("cmd_simulate", "orbits of the disks at a constant speed"),
    "sweep": ("cmd_sweep", "stability over a grid and/or random samples of case keys, against speed, into a Zarr "
                           "store"),
    "warm-up": ("cmd_warmup", "compile the numba kernels now (done once after install; otherwise on first use)"),
}


def build_parser(argv=None) -> argparse.ArgumentParser:
    """The command-line parser.

    ``argv``: the arguments it is built for; only the module of the command named among them is imported
    (and registers its options), every other command is listed by its line in :data:`COMMANDS`.  ``None``:
    the whole parser, every module imported.
    """
    parser = OneLineParser(prog="anisorotor",
                           description="Dynamics of anisotropic rotors (Malta 2009 and beyond).")
    parser.add_argument("--version", action=_Version)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    sub.required = True
    common = _common()
    listing = True  # the other commands by their lines: for the top level's help and its errors
    if argv is None:
        modules = {module for module, _ in COMMANDS.values()}
    else:  # the top level takes no option with a value: the first word that is no option names the command
        at = next((i for i, a in enumerate(argv) if not a.startswith("-")), len(argv))
        named = argv[at] if at < len(argv) else None
        modules = {COMMANDS[named][0]} if named in COMMANDS else set()
        # a known command parses without the others' entries (argparse's gettext makes each one cost ~5 ms)
        listing = not modules or any(a in ("-h", "--help") for a in argv[:at])
    for module in sorted(modules):
        importlib.import_module(f"{__name__}.{module}").register(sub, common)
    for name, (module, text) in COMMANDS.items():
        if module not in modules and listing:
            sub.add_parser(name, help=text, add_help=False)
    order = list(COMMANDS)
    sub._choices_actions.sort(key=lambda a: order.index(a.dest) if a.dest in order else len(order))
    for sp in sub.choices.values():  # what happens to outputs that exist, in every writing command's --help
        if any(o in ("--out", "--plot", "--store") for a in sp._actions for o in a.option_strings):
            sp.epilog = OUTPUTS
    return parser


class _Version(argparse.Action):
    """``--version``: the installed version, read from the package metadata only when asked."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings=option_strings, dest=dest, default=default, nargs=0,
                         help="show program's version number and exit")

    def __call__(self, parser, namespace, values, option_string=None):
        from anisorotor._version import __version__

        sys.stdout.write(f"anisorotor {__version__}\n")
        parser.exit()


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(argv).parse_args(argv)
    # loaded after parsing: --help, --version and a usage error need none of them
    import numpy as np

    from anisorotor.cases.files import CaseError
    from anisorotor.model.rotor import RotorError

    try:
        with np.errstate(all="ignore"):
            return int(args.func(args) or 0)
    except (CaseError, RotorError, UsageError, ValueError, FileNotFoundError, IsADirectoryError,
            PermissionError, np.linalg.LinAlgError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"anisorotor: error: {msg}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader (e.g. `| head`) went away: not an error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("anisorotor: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug, not bad input: one line, the traceback on request
        import os

        if os.environ.get("ANISOROTOR_DEBUG"):
            raise
        print(f"anisorotor: internal error: {type(exc).__name__}: {exc} (set ANISOROTOR_DEBUG=1 for the "
              "traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
