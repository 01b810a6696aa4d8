"""``ddr-escape explore``: serve the interactive explorer (:mod:`ddr_escape.web`) until Ctrl-C.

:func:`add_explore` adds the subcommand's parser; :func:`run_explore` runs it. The web
server (and the matplotlib colours it uses) is imported only when it runs.
"""

from __future__ import annotations

import argparse
import errno
import sys
import threading
import webbrowser
from typing import Any

from ._args import CLIError, add_subcommand, whole_number

__all__ = ["add_explore", "run_explore"]


def add_explore(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``ddr-escape explore`` (the interactive explorer) to ``subparsers``; return its
    parser."""
    p = add_subcommand(
        subparsers,
        "explore",
        "an interactive explorer in the browser",
        "Start a local web server with an interactive page: the partition of the reduced\n"
        "space, the value as a heat map, a state picked by clicking, its optimal play\n"
        "animated in reduced and realistic space, and plays of other strategies. Every\n"
        "number is the library's; the page loads nothing from outside the server. The\n"
        "address is printed; the page's URL holds the state and the parameters, so a link\n"
        "reproduces a view. Stop with Ctrl-C.",
        "  ddr-escape explore\n  ddr-escape explore --port 8080 --no-browser\n",
    )
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to bind (default 127.0.0.1: this machine only)",
    )
    p.add_argument(
        "--port",
        type=whole_number(0, 65535),
        default=8050,
        help="TCP port (default 8050; 0 picks a free one)",
    )
    p.add_argument("--no-browser", action="store_true", help="do not open a web browser")
    return p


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
    from ..web import make_server  # deferred: the web server (http.server, matplotlib)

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
