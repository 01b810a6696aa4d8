"""``ddr-escape explore``: serve the interactive explorer (:mod:`ddr_escape.web`) until Ctrl-C."""

from __future__ import annotations

import argparse
import errno
import sys
import threading
import webbrowser

from ..web import make_server
from .args import CLIError

__all__ = ["run_explore"]


def _open_browser(url: str) -> None:
    """Open the page in the user's browser, if there is one (never fails)."""
    try:
        webbrowser.open(url, new=2)
    except Exception:  # noqa: BLE001 (no browser, or a broken one: the URL is printed)
        pass


def run_explore(args: argparse.Namespace) -> int:
    """Bind the server, print its URL, open a browser unless ``--no-browser``, serve until Ctrl-C.

    Raises
    ------
    CLIError
        If the address cannot be bound (the port is in use, the host unknown).
    """
    try:
        server = make_server(args.host, args.port)
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            raise CLIError(
                f"--port: port {args.port} on {args.host} is in use; choose another "
                "with --port (0 picks a free one)"
            ) from None
        raise CLIError(f"--host/--port: cannot serve on {args.host}:{args.port}: "
                       f"{exc.strerror or exc}") from None
    url = server.url
    print(f"ddr-escape explorer at {url} (Ctrl-C to stop)", flush=True)
    threading.Thread(target=server.warm_up, daemon=True).start()  # the first click is quick
    if not args.no_browser:
        threading.Thread(target=_open_browser, args=(url,), daemon=True).start()
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr, flush=True)
    finally:
        server.server_close()
    return 0
