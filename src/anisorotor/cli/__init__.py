"""The ``anisorotor`` command.

Subcommands live in the modules ``cmd_*.py`` of this package; each defines
``register(subparsers, common)`` and is found automatically.  Bad input of any
kind ends with one line ``anisorotor: error: ...`` on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

__all__ = ["main", "console", "UsageError", "QUIET"]


def console() -> int:
    """The ``anisorotor`` executable (and ``python -m anisorotor``): :func:`main` on the process's arguments.

    The command line writes figure files only, so its default backend is one without a display, Agg, given as
    ``MPLBACKEND`` before matplotlib loads; a ``MPLBACKEND`` the user set stays.  :func:`main` itself, called
    from Python, leaves the backend alone: the caller's.
    """
    import os

    os.environ.setdefault("MPLBACKEND", "Agg")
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


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="anisorotor",
                           description="Dynamics of anisotropic rotors (Malta 2009 and beyond).")
    from anisorotor import __version__

    parser.add_argument("--version", action="version", version=f"anisorotor {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    sub.required = True
    common = _common()
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("cmd_"):
            importlib.import_module(f"{__name__}.{info.name}").register(sub, common)
    for sp in sub.choices.values():
        if any(o in ("--out", "--plot", "--store") for a in sp._actions for o in a.option_strings):
            sp.epilog = OUTPUTS
    return parser


def main(argv=None) -> int:
    import numpy as np

    from anisorotor.cases.files import CaseError
    from anisorotor.model.rotor import RotorError

    parser = build_parser()
    args = parser.parse_args(argv)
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
