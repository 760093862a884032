"""Running the workbench: a socket on 127.0.0.1 (port 0: a free one), the URL with its token printed
as the first line of output, uvicorn serving until Ctrl-C."""

from __future__ import annotations

import socket
import sys

from genlfd.errors import InvalidInput
from genlfd.workbench.security import new_token

HOST = "127.0.0.1"


def bind(port: int) -> socket.socket:
    """A listening socket on 127.0.0.1:``port`` (0 picks a free port)."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((HOST, int(port)))
    except OSError as error:
        sock.close()
        raise InvalidInput(f"cannot listen on {HOST}:{port}: {error.strerror or error}; try --port 0") from None
    sock.listen(64)
    return sock


def url(sock: socket.socket, token: str) -> str:
    return f"http://{HOST}:{sock.getsockname()[1]}/?token={token}"


def serve(bench, port: int = 8765, max_upload_mb: float = 50, token: str | None = None) -> None:
    """Serve ``bench`` until interrupted; prints ``workbench: URL`` first."""
    import uvicorn

    from genlfd.workbench.app import create_app

    token = token or new_token()
    sock = bind(port)
    print(f"workbench: {url(sock, token)}", flush=True)
    print(f"folder {bench.folder}; Ctrl-C stops the server (saved demonstrations are already on disk)",
          file=sys.stderr, flush=True)
    config = uvicorn.Config(create_app(bench, token, max_upload_mb), log_level="warning", access_log=False,
                            timeout_graceful_shutdown=5)
    try:
        uvicorn.Server(config).run(sockets=[sock])
    finally:
        sock.close()
        bench.close()


__all__ = ["serve", "bind", "url", "HOST"]
