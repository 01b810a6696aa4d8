"""Sphinx configuration of the ddr-escape documentation (``make docs`` builds it into site/).

The build is strict (``-W --keep-going -n``) and offline: no intersphinx, no downloads. The
notebooks (tutorials/ and the pages with code cells) are executed, and their outputs cached
in ``.docs-cache/`` (outside site/): a notebook runs again when its code cells change
(jupyter-cache's key) or when the library's source does (the cache directory's name is a
hash of ``src/``). ``make clean`` empties the cache.

Quiet under ``-q`` (no INFO lines of matplotlib or nbclient, no kernel warning):
docs/_ext/ddr_build.py says how.
"""

import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "_ext"))
import ddr_build  # noqa: E402  (docs/_ext: standard library only)

ddr_build.quiet_logging()  # before any extension or theme is imported

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE.parent / "src"))
# The gallery hook draws with Agg itself; the notebooks' kernel must keep its inline backend.
os.environ.pop("MPLBACKEND", None)
# The notebooks' kernel is a subprocess: it documents the same checkout as this build.
os.environ["PYTHONPATH"] = os.pathsep.join(
    filter(None, [str(HERE.parent / "src"), os.environ.get("PYTHONPATH")]))

import ddr_escape  # noqa: E402

# -- the notebooks' cache (outside site/) and kernel -----------------------------------------
CACHE = ROOT / ".docs-cache"
NOTEBOOK_CACHE = ddr_build.notebook_cache(CACHE, ROOT / "src")
ddr_gallery_cache = str(ddr_build.notebook_cache(CACHE, ROOT / "src", "gallery"))
ddr_build.quiet_kernel(CACHE)

project = "ddr-escape"
author = "ddr-escape developers"
copyright = "ddr-escape developers (MIT licence)"
version = release = ddr_escape.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",  # MathJax ships with the site: the pages render math offline too
    "numpydoc",
    "myst_nb",
    "ddr_docs",
]

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "**.ipynb_checkpoints", "_ext", "_static"]

# No network: no intersphinx mapping; MathJax is copied into the site (sphinx-mathjax-offline).
intersphinx_mapping: dict = {}

# -- autodoc / numpydoc --------------------------------------------------------------------
autodoc_typehints = "none"          # the numpydoc sections carry the types, with units
autodoc_member_order = "bysource"
autodoc_inherit_docstrings = False  # not the third-party bases' docstrings (gymnasium.Env)
autodoc_default_options = {"exclude-members": "__init__, __new__"}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set = set()

nitpicky = True
# Without intersphinx, names of numpy, the standard library and the extras cannot resolve;
# every name of ddr_escape must.
nitpick_ignore_regex = [
    ("py:.*", r"(numpy|np|npt|scipy|matplotlib|jax|dask|gymnasium|pettingzoo|collections|typing"
              r"|pathlib|enum|dataclasses|http|socketserver|argparse|concurrent)(\..*)?"),
    ("py:class", r"ddr_escape(\.\w+)*\._\w+"),   # private bases are not documented
    ("py:func", r"open"),
    ("py:mod", r"csv"),
]

# -- MyST and notebooks --------------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
nb_execution_mode = "cache"
nb_execution_cache_path = str(NOTEBOOK_CACHE)
nb_execution_raise_on_error = True
nb_execution_timeout = 180
nb_execution_show_tb = True
nb_merge_streams = True

# -- HTML ----------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"ddr-escape {release}"
html_static_path = ["_static"]
# code blocks wrap instead of hiding their ends; a wider text column on wide screens
html_css_files = ["ddr.css"]
html_show_sourcelink = False
