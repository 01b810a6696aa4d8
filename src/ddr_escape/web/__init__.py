"""Layer 7, the explorer: an interactive page in the browser, served by the standard library.

``ddr-escape explore`` (:mod:`ddr_escape.cli._explore`) starts :func:`make_server`
and opens the page. The server (:mod:`._server`, ``http.server``) serves the
page's files, shipped with the package under ``static/``, and a JSON API whose
every number comes from the library (:mod:`._api`); the query parameters are read
and checked by :mod:`._query` with the library's own rules and messages. It runs on a
fixed set of threads with bounded queues (:mod:`._connections`) and answers only requests
addressed to this machine (:mod:`._guard`; limits in docs/optional/explorer.md). The page
is plain JavaScript drawing on ``<canvas>``: nothing is loaded from outside the
server, and nothing of the solution is computed in the browser (it only draws,
interpolates the samples of a play for the animation and traces contour lines
on the value grid it is sent).

May use: every layer below (:mod:`ddr_escape.model` to :class:`ddr_escape.Game`);
the standard library and numpy. Nothing else: the ``web`` extra is empty.
"""

from ._api import ApiError
from ._server import ExplorerServer, make_server, serve_in_thread

__all__ = ["ApiError", "ExplorerServer", "make_server", "serve_in_thread"]
