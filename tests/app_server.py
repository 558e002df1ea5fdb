"""A live app server for the app's tests: uvicorn in a thread on a free port of 127.0.0.1."""

from __future__ import annotations

import json
import socket
import threading
import time
import urllib.error
import urllib.request


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class LiveServer:
    def __init__(self, token=None):
        import uvicorn

        from anisorotor.app import create_app

        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.app = create_app(token)
        self.server = uvicorn.Server(uvicorn.Config(self.app, host="127.0.0.1", port=self.port, log_level="warning"))
        self.thread = threading.Thread(target=self.server.run, daemon=True)

    def __enter__(self):
        self.thread.start()
        deadline = time.time() + 20
        while not self.server.started:
            if time.time() > deadline:
                raise RuntimeError("the app server did not start in 20 s")
            time.sleep(0.02)
        return self

    def __exit__(self, *exc):
        self.server.should_exit = True
        self.thread.join(10)
        self.app.state.app.jobs.shutdown()

    def request(self, path, body=None, headers=None, session="testsession0001"):
        data = None if body is None else json.dumps(body).encode()
        hdr = {"X-Session": session, **({"Content-Type": "application/json"} if body is not None else {})}
        hdr.update(headers or {})
        req = urllib.request.Request(self.url + path, data=data, headers=hdr, method="POST" if body is not None
                                     else "GET")
        try:
            with urllib.request.urlopen(req, timeout=60) as r:
                raw = r.read()
                kind = r.headers.get("content-type", "")
                return r.status, (json.loads(raw) if "json" in kind else raw)
        except urllib.error.HTTPError as exc:
            raw = exc.read()
            return exc.code, (json.loads(raw) if raw.startswith(b"{") else raw)

    def wait(self, job_id, session="testsession0001", timeout=60):
        deadline = time.time() + timeout
        while True:
            status, job = self.request(f"/api/jobs/{job_id}", session=session)
            assert status == 200, job
            if job["state"] not in ("queued", "running") or time.time() > deadline:
                return job
            time.sleep(0.05)
