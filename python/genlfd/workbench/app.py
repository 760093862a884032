"""The workbench's web application (Starlette): routes over a :class:`~genlfd.workbench.session.Workbench`.

Every request needs the token (:mod:`genlfd.workbench.security`); nothing is read from a path the
request names: demonstrations are addressed by number, photos by the random id their upload got,
static files by a fixed list, exports by fixed names.
"""

from __future__ import annotations

import json
from functools import partial
from importlib import resources
from typing import Any
from urllib.parse import parse_qs

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import JSONResponse, Response
from starlette.routing import Route

from genlfd.errors import FrameNotFound, GenlfdError
from genlfd.workbench import security
from genlfd.workbench.jobs import Busy
from genlfd.workbench.session import Workbench

STATIC = {"app.js": "text/javascript; charset=utf-8", "style.css": "text/css; charset=utf-8",
          "index.html": "text/html; charset=utf-8"}
MAX_JSON_BYTES = 4 << 20
_NO_CACHE = {"Cache-Control": "no-store"}


def static_file(name: str) -> bytes:
    return resources.files("genlfd.workbench").joinpath("static", name).read_bytes()


class TokenGuard:
    """ASGI middleware: 403 for any request without the token; the first page load sets it as a
    strict same-site cookie so the page's images and scripts carry it too."""

    def __init__(self, app, token: str):
        self.app, self.token = app, token

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope.get("headers", [])}
        cookies = {}
        for part in headers.get("cookie", "").split(";"):
            if "=" in part:
                k, v = part.strip().split("=", 1)
                cookies[k] = v
        given = (query.get("token") or [None])[0] or headers.get(security.TOKEN_HEADER) \
            or cookies.get(security.TOKEN_COOKIE)
        if not security.token_matches(self.token, given):
            response = JSONResponse({"error": "forbidden: open the workbench with the address it printed "
                                              "(it carries the token)"}, status_code=403)
            return await response(scope, receive, send)

        async def send_with_cookie(message):
            if message["type"] == "http.response.start" and scope.get("path") == "/":
                cookie = f"{security.TOKEN_COOKIE}={self.token}; Path=/; HttpOnly; SameSite=Strict"
                message = {**message, "headers": [*message.get("headers", []), (b"set-cookie", cookie.encode())]}
            await send(message)

        return await self.app(scope, receive, send_with_cookie)


def _error(error: Exception) -> JSONResponse:
    status = getattr(error, "status", None) or (409 if isinstance(error, Busy) else
                                                422 if isinstance(error, FrameNotFound) else 400)
    return JSONResponse({"error": str(error), "kind": type(error).__name__}, status_code=status, headers=_NO_CACHE)


async def _call(fn, *args) -> Any:
    return await run_in_threadpool(fn, *args)


async def _json_body(request: Request) -> dict:
    raw = await security.read_limited(request.stream(), MAX_JSON_BYTES, request.headers.get("content-length"))
    try:
        body = json.loads(raw or b"{}")
    except ValueError:
        raise GenlfdError("the request body is not JSON") from None
    if not isinstance(body, dict):
        raise GenlfdError("the request body must be a JSON object")
    return body


def create_app(bench: Workbench, token: str, max_upload_mb: float = security.DEFAULT_MAX_UPLOAD_MB) -> Starlette:
    """The application over ``bench``, guarded by ``token``; uploads up to ``max_upload_mb``."""
    limit = int(max_upload_mb * (1 << 20))

    def guarded(handler):
        async def endpoint(request: Request):
            try:
                result = await handler(request)
            except GenlfdError as error:
                return _error(error)
            if isinstance(result, Response):
                return result
            return JSONResponse(result, headers=_NO_CACHE)

        return endpoint

    def state() -> dict:
        return {"folder": str(bench.folder), "sim": None if bench.workcell is None else bench.workcell.info(),
                "listing": bench.listing(),
                "job": bench.jobs.snapshot(), "trained": bench.model is not None,
                "training": bench.training_result(), "test": bench.public_test(), "max_upload_mb": max_upload_mb}

    def picture(data: bytes, kind: str = "image/png") -> Response:
        return Response(data, media_type=kind, headers=_NO_CACHE)

    async def index(request):
        return Response(static_file("index.html"), media_type=STATIC["index.html"], headers=_NO_CACHE)

    async def static(request):
        name = request.path_params["name"]
        if name not in STATIC or name == "index.html":
            return JSONResponse({"error": "not found"}, status_code=404)
        return Response(static_file(name), media_type=STATIC[name], headers=_NO_CACHE)

    async def get_state(request):
        return await _call(state)

    async def demo_image(request):
        index = int(request.path_params["index"])
        path = await _call(bench.demo_image_file, index)
        return picture(path.read_bytes(), "image/png" if path.suffix == ".png" else "image/jpeg")

    async def shuffle(request):
        await _call(bench.shuffle)
        return await _call(state)

    async def scene_image(request):
        return picture(bench.sim().image(), "image/jpeg")

    async def pick(request):
        body = await _json_body(request)
        p = await _call(bench.sim().surface_point, body.get("u"), body.get("v"))
        return {"x": float(p[0]), "y": float(p[1]), "z": float(p[2])}

    async def preview(request):
        body = await _json_body(request)
        return await _call(bench.sim().preview, body.get("waypoints"))

    async def arm(request):
        body = await _json_body(request)
        return picture(await _call(bench.sim().arm_view, body.get("waypoints"), body.get("point")), "image/jpeg")

    async def save_sim(request):
        body = await _json_body(request)
        return await _call(bench.save_sim, body.get("waypoints"))

    async def upload_photo(request):
        data = await security.read_limited(request.stream(), limit, request.headers.get("content-length"))
        name = request.headers.get("x-filename", "upload")[:200]
        image = await _call(security.decode_image, data, name)
        return bench.photos.add(image)

    async def photo_image(request):
        image = bench.photos.get(request.path_params["pid"])
        from genlfd.workbench.overlays import encode

        return picture(await _call(encode, image, ".jpg"), "image/jpeg")

    async def save_photo(request):
        body = await _json_body(request)
        return await _call(partial(bench.save_photo, request.path_params["pid"], body.get("points"),
                                   body.get("camera"), body.get("name") or "photos"))

    async def train(request):
        return await _call(bench.start_training)

    async def job(request):
        return bench.jobs.snapshot()

    async def training_picture(request):
        index = int(request.path_params["index"])
        data = bench.training_pictures.get(index)
        if data is None:
            raise GenlfdError(f"no training picture of demonstration {index}; train first")
        return picture(data)

    async def test_sim(request):
        return await _call(bench.start_sim_test)

    async def test_photo(request):
        return await _call(bench.test_photo, request.path_params["pid"])

    async def test_picture(request):
        t = bench.test
        which = request.path_params["which"]
        if t is None or which not in t["pictures"]:
            raise GenlfdError("no test picture yet; test a scene first")
        return picture(t["pictures"][which])

    async def film(request):
        t, k = bench.test, int(request.path_params["k"])
        frames = (t or {}).get("film", [])
        if not 0 <= k < len(frames):
            raise GenlfdError(f"no picture {k} of the arm's motion; run the robot on a scene first")
        return picture(frames[k], "image/jpeg")

    async def export(request):
        name = request.path_params["name"]
        if name == "task.model":
            data, kind = await _call(bench.model_bytes), "application/octet-stream"
        elif name in ("path.csv", "path.json"):
            data = await _call(bench.path_export, name.split(".")[1])
            kind = "text/csv" if name.endswith("csv") else "application/json"
        else:
            return JSONResponse({"error": f"no export {name!r}; there are task.model, path.csv, path.json"},
                                status_code=404)
        return Response(data, media_type=kind,
                        headers={**_NO_CACHE, "Content-Disposition": f'attachment; filename="{name}"'})

    g = guarded
    routes = [
        Route("/", index),
        Route("/static/{name}", static),
        Route("/api/state", g(get_state)),
        Route("/api/demos/{index:int}/image", g(demo_image)),
        Route("/api/sim/shuffle", g(shuffle), methods=["POST"]),
        Route("/api/sim/image", g(scene_image)),
        Route("/api/sim/pick", g(pick), methods=["POST"]),
        Route("/api/sim/preview", g(preview), methods=["POST"]),
        Route("/api/sim/save", g(save_sim), methods=["POST"]),
        Route("/api/sim/arm", g(arm), methods=["POST"]),
        Route("/api/photos", g(upload_photo), methods=["POST"]),
        Route("/api/photos/{pid}", g(photo_image)),
        Route("/api/photos/{pid}/save", g(save_photo), methods=["POST"]),
        Route("/api/train", g(train), methods=["POST"]),
        Route("/api/job", g(job)),
        Route("/api/training/{index:int}.png", g(training_picture)),
        Route("/api/test/sim", g(test_sim), methods=["POST"]),
        Route("/api/test/photo/{pid}", g(test_photo), methods=["POST"]),
        Route("/api/test/{which}.png", g(test_picture)),
        Route("/api/test/film/{k:int}.jpg", g(film)),
        Route("/api/export/{name}", g(export)),
    ]
    app = Starlette(routes=routes)
    app.add_middleware(TokenGuard, token=token)
    return app


__all__ = ["create_app", "TokenGuard"]
