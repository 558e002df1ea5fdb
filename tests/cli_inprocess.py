"""The command line run in the test's own process: ``anisorotor.cli.main`` with its standard streams captured.

A test about what a command prints or its exit status (not about the process: that is
tests/test_cli_errors.py::test_exit_status_from_a_real_process, and the entry point's backend in
test_main_leaves_the_callers_backend_and_the_command_defaults_to_agg) need not start ``python -m anisorotor``:
each start imports the package and loads the compiled kernels again, one to two seconds a call.
"""

from __future__ import annotations

import contextlib
import io
import types
import warnings

#: the warnings an interpreter started without -W does not print (Python's default filters)
_SILENT = (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning)


def run(*argv: str) -> types.SimpleNamespace:
    """Run ``anisorotor ARGV`` in-process, as ``subprocess.run(..., capture_output=True, text=True)`` would.

    Parameters
    ----------
    *argv : str
        The command line after ``anisorotor``.

    Returns
    -------
    types.SimpleNamespace
        ``returncode``, ``stdout`` and ``stderr`` of the command: argparse's refusals are exit status 2 with
        their message on stderr, and a warning the command raises is printed on stderr as the interpreter would
        print it (so that a test counting stderr lines sees it).
    """
    from anisorotor.cli import main

    out, err = io.StringIO(), io.StringIO()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(list(argv))
            except SystemExit as exc:  # argparse's own refusals and --help
                code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
                if isinstance(exc.code, str):  # as the interpreter does: the message on stderr
                    print(exc.code, file=err)
    for w in caught:
        if not issubclass(w.category, _SILENT):
            err.write(warnings.formatwarning(w.message, w.category, w.filename, w.lineno, w.line))
    return types.SimpleNamespace(returncode=code, stdout=out.getvalue(), stderr=err.getvalue())
