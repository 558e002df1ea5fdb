"""``anisorotor serve --host 0.0.0.0`` prints addresses another computer can open (this computer's name and
its reachable IP addresses), never ``http://0.0.0.0:PORT/``, which no browser elsewhere can open."""

from __future__ import annotations

import io
import socket

import uvicorn

import anisorotor.app as app


def _lan(monkeypatch):
    infos = [(socket.AF_INET, socket.SOCK_STREAM, 6, "", (ip, 0)) for ip in ("127.0.1.1", "192.168.1.7")]
    infos.append((socket.AF_INET6, socket.SOCK_STREAM, 6, "", ("fe80::1", 0, 0, 0)))
    infos.append((socket.AF_INET6, socket.SOCK_STREAM, 6, "", ("2001:db8::7", 0, 0, 0)))
    monkeypatch.setattr(socket, "gethostname", lambda: "bench-pc")
    monkeypatch.setattr(socket, "getaddrinfo", lambda *a, **k: infos)


def test_wildcard_hosts_give_the_computers_name_and_reachable_addresses(monkeypatch):
    _lan(monkeypatch)
    assert app.addresses("0.0.0.0") == ["bench-pc", "192.168.1.7"]  # IPv4 only: 0.0.0.0 listens on IPv4
    assert app.addresses("::") == ["bench-pc", "192.168.1.7", "[2001:db8::7]"]
    assert app.addresses("127.0.0.1") == ["localhost"] and app.addresses("10.0.0.2") == ["10.0.0.2"]


def test_serve_prints_openable_urls_with_the_token(monkeypatch):
    _lan(monkeypatch)
    ran = {}
    monkeypatch.setattr(uvicorn, "run", lambda asgi, host, port, log_level: ran.update(host=host, port=port))
    out = io.StringIO()
    app.serve("0.0.0.0", 8123, open_browser=False, token="abcdefgh1", stream=out)
    text = out.getvalue()
    assert ran == {"host": "0.0.0.0", "port": 8123}
    assert "0.0.0.0:8123/" not in text.replace("listening on 0.0.0.0:8123", "")
    assert "http://bench-pc:8123/?token=abcdefgh1" in text and "http://192.168.1.7:8123/?token=abcdefgh1" in text
