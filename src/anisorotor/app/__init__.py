"""A local web app over the package: ``anisorotor serve`` (the ``app`` extra: ``pip install anisorotor[app]``).

The case on screen (opened, uploaded or started empty; edited in forms checked by the command line's
case schema; drawn; downloaded as TOML) and every analysis a click away, run in background workers
with progress and cancel; see ``docs/app.md``. :func:`serve` runs it; :func:`create_app` is the ASGI
application (for tests and for other servers).
"""

from __future__ import annotations

import secrets
import socket
import sys
import threading
import webbrowser

__all__ = ["create_app", "serve", "is_local", "server_token", "addresses"]

LOCAL = ("127.0.0.1", "localhost", "::1")
#: hosts that listen on every interface of this computer: no other computer can open them as an address
WILDCARD = ("0.0.0.0", "::", "")


def is_local(host: str) -> bool:
    """Whether ``host`` is this computer only (the loopback addresses).

    Examples
    --------
    >>> is_local("127.0.0.1"), is_local("0.0.0.0")
    (True, False)
    """
    return host in LOCAL


def addresses(host: str) -> list[str]:
    """The addresses a browser opens the app at, listening on ``host``: ``localhost`` for the loopback; for a
    host that listens on every interface (``0.0.0.0``, ``::``), this computer's name and its addresses other
    computers can reach (loopback ones left out); any other host as it is (IPv6 in brackets).

    Examples
    --------
    >>> addresses("127.0.0.1"), addresses("192.168.1.7"), addresses("::1")
    (['localhost'], ['192.168.1.7'], ['[::1]'])
    >>> "0.0.0.0" in addresses("0.0.0.0")
    False
    """
    if host in ("127.0.0.1", "localhost"):
        return ["localhost"]
    if host not in WILDCARD:
        return [f"[{host}]" if ":" in host else host]
    name = socket.gethostname()
    try:
        found = {str(info[4][0]) for info in socket.getaddrinfo(name, None, proto=socket.IPPROTO_TCP)}
    except OSError:  # the name does not resolve: the name alone
        found = set()
    ips = sorted(a for a in found if not (a.startswith("127.") or a == "::1" or a.startswith("fe80")))
    if host == "0.0.0.0":
        ips = [a for a in ips if ":" not in a]  # IPv4 only listens on IPv4
    return [name] + [f"[{a}]" if ":" in a else a for a in ips]


def server_token(host: str, token: str | None) -> tuple[str | None, bool]:
    """(token, generated): off localhost a token is required; none given, one is generated."""
    if token is not None:
        if len(token) < 8:
            raise ValueError("--token: at least 8 characters")
        return token, False
    if is_local(host):
        return None, False
    return secrets.token_urlsafe(24), True


def create_app(token: str | None = None, local: bool = True):
    """The Starlette application (see :mod:`anisorotor.app.server`)."""
    # loaded here on purpose: Starlette is the optional 'app' extra, and the CLI imports this package to parse
    from anisorotor.app.server import create_app as _create

    return _create(token, local)


def serve(host: str = "127.0.0.1", port: int = 8050, open_browser: bool = True, token: str | None = None,
          stream=None) -> None:
    """Run the app with uvicorn until interrupted; print the address (with the token, if any) first.

    Figures are drawn in worker threads: pick a non-interactive matplotlib backend first (``anisorotor
    serve`` has Agg by default, ``MPLBACKEND`` from :func:`anisorotor.cli.console`; the library picks none).
    """
    import uvicorn

    stream = stream or sys.stdout
    token, generated = server_token(host, token)
    query = f"?token={token}" if token else ""
    urls = [f"http://{a}:{port}/{query}" for a in addresses(host)]
    if not is_local(host):
        print(f"anisorotor serve: listening on {host}:{port}, reachable from other computers; every request "
              f"needs the token{' (generated; pass --token to choose one)' if generated else ''}", file=stream)
    print(f"anisorotor serve: open {urls[0]}  (Ctrl-C stops)", file=stream, flush=True)
    for url in urls[1:]:
        print(f"anisorotor serve: or {url}", file=stream, flush=True)
    app = create_app(token, is_local(host))
    if open_browser:  # this computer's browser: the loopback, which every host listens on but a named one
        here = urls[0] if host not in WILDCARD else f"http://{'[::1]' if host == '::' else '127.0.0.1'}:{port}/{query}"
        threading.Timer(1.0, webbrowser.open, args=(here,)).start()
    try:
        uvicorn.run(app, host=host, port=port, log_level="warning")
    finally:
        app.state.app.jobs.shutdown()
