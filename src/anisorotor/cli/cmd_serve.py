"""Subcommand ``serve``: the local web app (the ``app`` extra)."""

from __future__ import annotations

from anisorotor.cli import UsageError
from anisorotor.cli.common import count
from anisorotor import app


def register(sub, common):
    p = sub.add_parser("serve", help="a local web app: the case on screen, every analysis a click away")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1, this computer only; any other needs a token)")
    p.add_argument("--port", type=int, default=8050, help="port (default 8050)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser tab")
    p.add_argument("--token", default=None,
                   help="a secret every request must carry (required off localhost; generated when not given)")
    p.set_defaults(func=cmd_serve)


def cmd_serve(args):
    count(args.port, "--port", 1, 65535)
    if not args.host.strip():  # the socket layer takes "" for every interface: say it, do not guess it
        raise UsageError("--host: empty; give an address (127.0.0.1, this computer only, or 0.0.0.0, every interface)")
    if args.token is not None and (len(args.token) < 8 or not all(c.isalnum() or c in "-_.~" for c in args.token)):
        raise UsageError("--token: at least 8 letters, digits or -_.~ (it goes into the page's address)")
    try:
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
    except ImportError:
        raise UsageError("serve: needs the 'app' extra: pip install 'anisorotor[app]'") from None
    import errno
    import socket

    try:  # a port in use or not allowed: one line now, not a server log later
        with socket.socket(socket.AF_INET6 if ":" in args.host else socket.AF_INET) as probe:
            probe.bind((args.host, args.port))
    except (socket.gaierror, UnicodeError) as exc:  # the address, not the port
        raise UsageError(f"--host: {args.host!r} is not an address of this computer "
                         f"({getattr(exc, 'strerror', None) or exc})") from None
    except OSError as exc:
        if exc.errno == errno.EADDRNOTAVAIL:
            raise UsageError(f"--host: {args.host} is not an address of this computer "
                             f"({exc.strerror or exc})") from None
        raise UsageError(f"--port: cannot listen on {args.host}:{args.port} ({exc.strerror or exc})") from None
    app.serve(args.host, args.port, open_browser=not args.no_browser, token=args.token)
    return 0
