"""The web app: a Starlette application (routes and JSON; the page is plain HTML and JavaScript in
``static/``, the plots Plotly.js from the installed ``plotly`` package, nothing from outside).

Safety, as the command line's: nothing typed is a path (a built-in case is opened by its name from
:func:`anisorotor.cases.files.list_cases`, files are served from a fixed list), uploads are size-limited and
parsed as TOML only, parameters are read as numbers or compared with lists of choices, nothing is
evaluated; requests outside the command line's limits are refused with its messages. Requests must
come from the page itself (JSON bodies, same origin, a local host name when bound to localhost), and
with a token when one is set (required off localhost).
"""

from __future__ import annotations

import json
import secrets
from importlib import resources

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import JSONResponse, RedirectResponse, Response
from starlette.routing import Route

from anisorotor import __version__
from anisorotor.cases.requests import plain
from anisorotor.cases.files import CaseError
from anisorotor.model.rotor import RotorError
from anisorotor.app import cases
from anisorotor.app.analyses import ANALYSES, mode_shape, prepare
from anisorotor.app.jobs import JobError, JobManager
from anisorotor.app.render import MEDIA, result_bytes
from anisorotor.app.schema import schema

#: the largest request body, bytes: a case (the upload limit) with room for the JSON around it
MAX_BODY = 4 * cases.MAX_UPLOAD_BYTES
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1", "[::1]")
COOKIE = "anisorotor_token"
STATIC = {"app.js": "text/javascript", "app.css": "text/css", "index.html": "text/html"}


class Refused(ValueError):
    """A request refused before it reaches the package: ``status`` is the HTTP status."""

    def __init__(self, message: str, status: int = 400):
        super().__init__(message)
        self.status = status


def describe(exc: Exception) -> dict:
    """``{"key", "message"}`` of an error: the field at fault and the command line's reason."""
    return cases.field_error(exc)


def hostname(host_header: str) -> str:
    """The host name of a ``Host`` header, without its port.

    Examples
    --------
    >>> hostname("127.0.0.1:8050"), hostname("[::1]:8050"), hostname("localhost")
    ('127.0.0.1', '[::1]', 'localhost')
    """
    if host_header.startswith("["):
        return host_header.split("]")[0] + "]"
    return host_header.rsplit(":", 1)[0] if host_header.count(":") == 1 else host_header


def _plotly_js() -> bytes:
    return (resources.files("plotly") / "package_data" / "plotly.min.js").read_bytes()


class App:
    """The state of one server: the token, the host it is bound to, the jobs of every tab."""

    def __init__(self, token: str | None = None, local: bool = True):
        self.token = token
        self.local = local
        self.jobs = JobManager(describe_error=describe)
        self._static = {name: (resources.files(__package__) / "static" / name).read_bytes() for name in STATIC}
        self._static["plotly.min.js"] = _plotly_js()

    # ------------------------------------------------------------ checks on every request
    def guard(self, request: Request) -> None:
        host = hostname(request.headers.get("host") or "")
        if self.local and host not in LOCAL_HOSTS:
            raise Refused(f"host: {host!r} is not this computer (the app is bound to localhost)", 403)
        if self.token is not None:
            given = (request.headers.get("x-anisorotor-token") or request.cookies.get(COOKIE)
                     or request.query_params.get("token") or "")
            if not secrets.compare_digest(given.encode(), self.token.encode()):
                raise Refused("token: this server needs its token (open the address it printed)", 401)
        if request.method == "POST":
            origin = request.headers.get("origin")
            if origin is not None and origin.split("://", 1)[-1] != request.headers.get("host"):
                raise Refused(f"origin: requests must come from the app's own page, not {origin}", 403)
            if request.headers.get("content-type", "").split(";")[0].strip() != "application/json":
                raise Refused("content-type: the app takes JSON bodies only", 415)

    async def body(self, request: Request) -> dict:
        size = int(request.headers.get("content-length") or 0)
        if size > MAX_BODY:
            raise Refused(f"request: {size} bytes, more than the {MAX_BODY // 1024} kB allowed", 413)
        data = b""
        async for chunk in request.stream():
            data += chunk
            if len(data) > MAX_BODY:
                raise Refused(f"request: more than the {MAX_BODY // 1024} kB allowed", 413)
        try:
            out = json.loads(data or b"{}")
        except ValueError:
            raise Refused("request: not JSON") from None
        if not isinstance(out, dict):
            raise Refused("request: expected a JSON object")
        return out

    def session(self, request: Request, data: dict | None = None) -> str:
        s = (data or {}).get("session") or request.headers.get("x-session") or request.query_params.get("session")
        if not isinstance(s, str) or not 8 <= len(s) <= 64 or not s.replace("-", "").isalnum():
            raise Refused("session: missing (reload the page)")
        return s

    # ------------------------------------------------------------ routes
    async def index(self, request: Request):
        token = request.query_params.get("token")
        if token is not None and self.token is not None and secrets.compare_digest(token.encode(),
                                                                                     self.token.encode()):
            response = RedirectResponse("/", 303)
            response.set_cookie(COOKIE, token, httponly=True, samesite="strict")
            return response
        return Response(self._static["index.html"], media_type="text/html")

    async def static(self, request: Request):
        name = request.path_params["name"]
        if name not in self._static or name == "index.html":
            raise Refused(f"static: no file {name!r}", 404)
        kind = STATIC.get(name, "text/javascript")
        return Response(self._static[name], media_type=kind, headers={"cache-control": "max-age=3600"})

    async def info(self, request: Request):
        return {"version": __version__, "cases": cases.catalogue(), "schema": schema(),
                "section_keys": cases.section_keys(), "analyses": list(ANALYSES),
                "max_upload": cases.MAX_UPLOAD_BYTES, "empty": cases.EMPTY_CASE}

    async def case(self, request: Request):
        return {"case": cases.builtin(request.path_params["name"])}

    async def upload(self, request: Request):
        data = await self.body(request)
        text = data.get("text")
        if not isinstance(text, str):
            raise Refused("upload: expected the file's text")
        raw = cases.parse_upload(text)
        return {"case": raw, "check": await run_in_threadpool(cases.check, raw)}

    async def check(self, request: Request):
        data = await self.body(request)
        return await run_in_threadpool(cases.check, data.get("case"))

    async def toml(self, request: Request):
        data = await self.body(request)
        text = await run_in_threadpool(cases.to_toml, data.get("case"))
        return Response(text, media_type="application/toml")

    async def submit(self, request: Request):
        data = await self.body(request)
        session = self.session(request, data)
        work = await run_in_threadpool(prepare, str(data.get("analysis")), data.get("case"), data.get("params"))
        return self.jobs.submit(session, str(data.get("analysis")), work).status()

    async def shape(self, request: Request):
        """One mode's shape at one speed of a Campbell result (:func:`~anisorotor.app.analyses.mode_shape`): a modal
        analysis at one speed, quick, answered at once rather than queued as a job.
        """
        data = await self.body(request)
        self.session(request, data)
        return await run_in_threadpool(mode_shape, data.get("case"), data.get("params"))

    async def job(self, request: Request):
        return self.jobs.get(request.path_params["id"], self.session(request)).status()

    async def cancel(self, request: Request):
        await self.body(request)
        return self.jobs.cancel(request.path_params["id"], self.session(request)).status()

    async def download(self, request: Request):
        job = self.jobs.get(request.path_params["id"], self.session(request))
        part, fmt = request.path_params["part"], request.path_params["fmt"]
        if part not in job.results or fmt not in MEDIA:
            raise Refused(f"download: no {part}.{fmt} in this job ({', '.join(job.results) or 'no results'}; "
                          f"formats {', '.join(MEDIA)})", 404)
        # a figure drawn on the page's axes: the view says which keywords of the result's plot() it takes
        plot = (job.view or {}).get("plot", {}).get(part, {})
        data = await run_in_threadpool(result_bytes, job.results[part], fmt, plot)
        return Response(data, media_type=MEDIA[fmt], headers={
            "content-disposition": f'attachment; filename="{job.analysis}-{part}.{fmt}"'})


def _endpoint(app: App, method):
    async def handle(request: Request):
        try:
            app.guard(request)
            out = await method(request)
        except Refused as exc:
            return JSONResponse({"error": {"key": "", "message": str(exc)}}, exc.status)
        except (CaseError, RotorError, JobError, ValueError, KeyError, TypeError) as exc:
            # bad input (the command line's exit status 2): the field and the reason, never a traceback
            return JSONResponse({"error": describe(exc)}, 400)
        except Exception as exc:  # a bug, not bad input: one line, as the command line's internal error
            return JSONResponse({"error": {"key": "", "message": f"internal error: {type(exc).__name__}: {exc}"}}, 500)
        return JSONResponse(plain(out)) if isinstance(out, dict) else out

    return handle


def create_app(token: str | None = None, local: bool = True) -> Starlette:
    """The ASGI application; ``token`` (if any) is required of every request; ``local``: bound to localhost."""
    app = App(token, local)
    routes = [
        Route("/", _endpoint(app, app.index)),
        Route("/static/{name}", _endpoint(app, app.static)),
        Route("/api/info", _endpoint(app, app.info)),
        Route("/api/cases/{name}", _endpoint(app, app.case)),
        Route("/api/upload", _endpoint(app, app.upload), methods=["POST"]),
        Route("/api/check", _endpoint(app, app.check), methods=["POST"]),
        Route("/api/toml", _endpoint(app, app.toml), methods=["POST"]),
        Route("/api/jobs", _endpoint(app, app.submit), methods=["POST"]),
        Route("/api/shape", _endpoint(app, app.shape), methods=["POST"]),
        Route("/api/jobs/{id}", _endpoint(app, app.job)),
        Route("/api/jobs/{id}/cancel", _endpoint(app, app.cancel), methods=["POST"]),
        Route("/api/jobs/{id}/{part}.{fmt}", _endpoint(app, app.download)),
    ]
    star = Starlette(routes=routes)
    star.state.app = app
    return star
