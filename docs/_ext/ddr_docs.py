"""Sphinx extension of the ddr-escape documentation: API pages, the gallery, re-exports.

Three jobs, all at build time and offline:

* ``builder-inited``: write one reST page per public module of ``ddr_escape`` into
  ``api/generated/`` (each name of the module's ``__all__`` is documented once, in the module that
  defines it; a re-export is a link to that place);
* ``builder-inited``: regenerate the paper's figures (``ddr_escape.viz.figures``, Agg backend) into
  ``_generated/gallery/`` for the gallery page;
* ``missing-reference``: a reference to a re-exported name (``ddr_escape.Game``,
  ``ddr_escape.solve``, a subpackage's re-export) resolves to the object's documented home, so a
  docstring may name the public path; a reference to a name that does not exist still fails.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
import shutil
from pathlib import Path

from sphinx.application import Sphinx
from sphinx.pycode import ModuleAnalyzer
from sphinx.util.nodes import make_refnode

PACKAGE = "ddr_escape"
PRIVATE = {"ddr_escape.__main__", "ddr_escape._version", "ddr_escape._compat"}


def public_modules() -> list[str]:
    """The public modules of the package, in import order (private ones left out)."""
    pkg = importlib.import_module(PACKAGE)
    names = [PACKAGE]
    for info in pkgutil.walk_packages(pkg.__path__, PACKAGE + "."):
        if info.name in PRIVATE or any(p.startswith("_") for p in info.name.split(".")[1:]):
            continue
        names.append(info.name)
    return names


def _defines(module, name: str) -> bool:
    """Whether ``module``'s own source assigns ``name`` at the top level (a constant's home)."""
    try:
        source = inspect.getsource(module)
    except (OSError, TypeError):
        return False
    return re.search(rf"^{re.escape(name)}\s*(:[^=\n]*)?=", source, re.MULTILINE) is not None


def home_of(modname: str, name: str) -> str:
    """The dotted path where ``modname.name`` is documented (its defining module)."""
    module = importlib.import_module(modname)
    obj = getattr(module, name)
    if inspect.ismodule(obj):
        return obj.__name__
    if inspect.isclass(obj) or inspect.isfunction(obj):
        home = getattr(obj, "__module__", modname)
        if home in PRIVATE or home.split(".")[0] != PACKAGE:
            return f"{modname}.{name}"
        return f"{home}.{getattr(obj, '__qualname__', name)}"
    if _defines(module, name):
        return f"{modname}.{name}"
    for other in public_modules():
        mod = importlib.import_module(other)
        if other != modname and getattr(mod, name, None) is obj and _defines(mod, name):
            return f"{other}.{name}"
    return f"{modname}.{name}"


def _kind(obj) -> str:
    if inspect.isclass(obj):
        return "autoclass"
    if inspect.isroutine(obj):
        return "autofunction"
    return "autodata"


def _has_doc_comment(modname: str, name: str) -> bool:
    """Whether ``name`` has a docstring or ``#:`` comment after its assignment in ``modname``."""
    try:
        return ("", name) in ModuleAnalyzer.for_module(modname).find_attr_docs()
    except Exception:  # noqa: BLE001 - no source: no doc comment
        return False


def module_page(modname: str) -> str:
    """The reST of one module's API page."""
    module = importlib.import_module(modname)
    title = f"``{modname}``"
    lines = [title, "=" * len(title), "", f".. automodule:: {modname}", "   :no-members:", ""]
    public = list(getattr(module, "__all__", []))
    own, reexported = [], []
    for name in public:
        home = home_of(modname, name)
        (own if home == f"{modname}.{name}" else reexported).append((name, home))
    if reexported:
        lines += ["Re-exported here", "----------------", ""]
        lines += [".. list-table::", "   :header-rows: 1", "", "   * - name", "     - defined in"]
        for name, home in reexported:
            role = "mod" if inspect.ismodule(getattr(module, name)) else "obj"
            lines += [f"   * - ``{modname}.{name}``", f"     - :{role}:`{home}`"]
        lines.append("")
    if own:
        lines += ["Contents", "--------", ""]
        for name, _ in own:
            obj = getattr(module, name)
            directive = _kind(obj)
            if directive == "autodata" and not _has_doc_comment(modname, name):
                # a constant without a doc comment: its value, not the docstring of its type
                lines += [f".. py:data:: {modname}.{name}", f"   :value: {obj!r}", ""]
                continue
            lines.append(f".. {directive}:: {modname}.{name}")
            if directive == "autoclass":
                lines += ["   :members:", "   :show-inheritance:"]
            if directive == "autodata":
                lines.append("   :no-value:")
            lines.append("")
    return "\n".join(lines) + "\n"


def write_api(app: Sphinx) -> None:
    """Write ``api/generated/<module>.rst`` for every public module and the index's toctree."""
    out = Path(app.srcdir) / "api" / "generated"
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    modules = public_modules()
    for modname in modules:
        (out / f"{modname}.rst").write_text(module_page(modname), encoding="utf-8")
    toc = ["Modules", "=======", "", ".. toctree::", "   :maxdepth: 1", ""]
    toc += [f"   {m}" for m in modules]
    (out / "modules.rst").write_text("\n".join(toc) + "\n", encoding="utf-8")


def write_gallery(app: Sphinx) -> None:
    """Regenerate the paper's Figs. 1-6 into ``_generated/gallery/`` (Agg backend).

    With ``ddr_gallery_cache`` set (docs/conf.py: a directory named by a hash of the
    library's source) the figures are drawn once per source and copied from there.
    """
    out = Path(app.srcdir) / "_generated" / "gallery"
    out.mkdir(parents=True, exist_ok=True)
    cache = Path(app.config.ddr_gallery_cache) if app.config.ddr_gallery_cache else None
    done = cache / "complete" if cache else None
    if done is not None and done.is_file():
        for png in cache.glob("*.png"):
            shutil.copy2(png, out / png.name)
        return
    import matplotlib  # deferred: the documentation build only

    matplotlib.use("Agg")
    from ddr_escape.viz.figures import write_paper_figures  # deferred: imports matplotlib

    write_paper_figures(out, "png", dpi=110)
    if done is not None:
        cache.mkdir(parents=True, exist_ok=True)
        for png in out.glob("*.png"):
            shutil.copy2(png, cache / png.name)
        done.write_text("the figures of this source are all here\n", encoding="utf-8")


def canonical(target: str) -> str | None:
    """The documented home of a dotted ``ddr_escape`` name, following imports, or None."""
    parts = target.split(".")
    for i in range(len(parts), 0, -1):
        modname = ".".join(parts[:i])
        try:
            obj = importlib.import_module(modname)
        except ImportError:
            continue
        path, owner = modname, obj
        for attr in parts[i:]:
            obj = getattr(owner, attr, None)
            if obj is None:
                return None
            if inspect.isclass(obj) or inspect.isroutine(obj) or hasattr(obj, "__wrapped__"):
                home = getattr(obj, "__module__", "") or ""
                path = (f"{home}.{obj.__qualname__}" if home.startswith(PACKAGE)
                        else f"{path}.{attr}")
            elif inspect.ismodule(owner) and inspect.ismodule(obj):
                path = obj.__name__
            elif inspect.ismodule(owner) and attr in getattr(owner, "__all__", ()):
                path = home_of(owner.__name__, attr)
            else:
                path = f"{path}.{attr}"
            owner = obj
        return path
    return None


def resolve_reexport(app: Sphinx, env, node, contnode):
    """Resolve a Python reference to a re-exported or imported name at the object's home."""
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"].lstrip(".~")
    modname = node.get("py:module") or ""
    classname = node.get("py:class") or ""
    candidates = [target]
    if modname and classname:
        candidates.append(f"{modname}.{classname}.{target}")
    if modname:
        candidates.append(f"{modname}.{target}")
    domain = env.get_domain("py")
    for cand in candidates:
        if not cand.startswith(PACKAGE + ".") and cand != PACKAGE:
            continue
        try:
            home = canonical(cand)
        except Exception:  # noqa: BLE001 - an import error is an unresolved reference
            home = None
        if home is None:
            continue
        for table in (domain.objects, domain.modules):
            if home in table:
                entry = table[home]
                return make_refnode(app.builder, node["refdoc"], entry.docname, entry.node_id,
                                    contnode, home)
    return None


_LITERAL = re.compile(r"(``.+?``|`[^`]+`)")


def escape_bars(app: Sphinx, what, name, obj, options, lines: list[str]) -> None:
    """Escape ``|`` outside literals and roles: the docstrings write |x| for a norm.

    reST would read ``|x|`` as a substitution; the docstrings never use substitutions, so every
    bar outside backticks is text. Grid-table lines (``+---`` or ``| ... |``) are left alone.
    """
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        grid = stripped.startswith("+") or (stripped.startswith("|") and stripped.endswith("|"))
        if "|" not in line or grid:
            continue
        pieces = _LITERAL.split(line)
        lines[i] = "".join(p if k % 2 else p.replace("|", "\\|") for k, p in enumerate(pieces))


def setup(app: Sphinx) -> dict:
    app.add_config_value("ddr_gallery_cache", "", "env")
    app.connect("builder-inited", write_api)
    app.connect("builder-inited", write_gallery)
    app.connect("missing-reference", resolve_reexport)
    app.connect("autodoc-process-docstring", escape_bars, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}


__all__ = ["canonical", "escape_bars", "home_of", "module_page", "public_modules", "setup"]
