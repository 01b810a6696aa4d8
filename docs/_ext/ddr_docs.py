"""Sphinx extension of the ddr-escape documentation: API pages, the gallery, re-exports.

Three jobs, all at build time and offline:

* ``builder-inited``: write one reST page per public module of ``ddr_escape`` (the package,
  :mod:`ddr_escape.game` and each subpackage) into ``api/generated/``, and one per internal
  (private) module. Each public name (an entry of a public module's ``__all__``) is documented
  once, on the page of the public module that lists it, its subpackage's before the package's;
  an internal page documents the names of its module's ``__all__`` that no public list holds,
  and links the others to their public page;
* ``builder-inited``: regenerate the paper's figures (``ddr_escape.viz.write_paper_figures``,
  Agg backend) into ``_generated/gallery/`` for the gallery page;
* ``missing-reference``: a reference to a re-exported name (``ddr_escape.Game``,
  ``ddr_escape.solve``, ``ddr_escape.sim._arcs.escape_many``, an old module path such as
  ``ddr_escape.sim._arcs``) resolves to the object's documented home, so a docstring may name
  the defining module or the public path; a reference to a name that does not exist still fails.
"""

from __future__ import annotations

import functools
import importlib
import inspect
import pkgutil
import re
import shutil
import warnings
from pathlib import Path

from sphinx.application import Sphinx
from sphinx.pycode import ModuleAnalyzer
from sphinx.util.nodes import make_refnode

PACKAGE = "ddr_escape"
NEVER = {"ddr_escape.__main__", "ddr_escape._version", "ddr_escape._compat", "ddr_escape._lazy"}
"""Modules without a page: the command's entry, the version, the import machinery."""


def is_private(modname: str) -> bool:
    """Whether a dotted module name has a part with a leading underscore (below the package)."""
    return any(p.startswith("_") for p in modname.split(".")[1:])


def public_package(modname: str) -> str:
    """The public module of a dotted name: its parts up to the first private one."""
    parts = modname.split(".")
    keep = next((i for i, p in enumerate(parts) if i and p.startswith("_")), len(parts))
    return ".".join(parts[:keep])


@functools.cache
def all_modules() -> tuple[str, ...]:
    """Every module of the package that gets a page, in import order (public and internal)."""
    pkg = importlib.import_module(PACKAGE)
    names = [PACKAGE]
    for info in pkgutil.walk_packages(pkg.__path__, PACKAGE + "."):
        if info.name not in NEVER:
            names.append(info.name)
    return tuple(names)


def public_modules() -> list[str]:
    """The public modules of the package, in import order (private ones left out)."""
    return [m for m in all_modules() if not is_private(m)]


def internal_modules() -> list[str]:
    """The private modules of the public packages: documented on pages marked internal."""
    return [m for m in all_modules() if is_private(m)]


def _defines(module, name: str) -> bool:
    """Whether ``module``'s own source assigns ``name`` at the top level (a constant's home)."""
    try:
        source = inspect.getsource(module)
    except (OSError, TypeError):
        return False
    return re.search(rf"^{re.escape(name)}\s*(:[^=\n]*)?=", source, re.MULTILINE) is not None


def _listed(modname: str, name: str, obj) -> bool:
    module = importlib.import_module(modname)
    return name in getattr(module, "__all__", ()) and getattr(module, name, None) is obj


def defining_module(modname: str, name: str) -> str | None:
    """The module of the package that defines ``modname.name`` (a class, function or constant)."""
    obj = getattr(importlib.import_module(modname), name)
    home = getattr(obj, "__module__", None)
    if (isinstance(home, str) and home.split(".")[0] == PACKAGE and home in _modules()
            and getattr(importlib.import_module(home), name, None) is obj):
        return home
    if inspect.isclass(obj) or inspect.isroutine(obj):
        return None  # defined outside the package, or under another name
    for other in (modname, *all_modules()):
        mod = importlib.import_module(other)
        if getattr(mod, name, None) is obj and _defines(mod, name):
            return other
    return None


def _modules() -> set[str]:
    return set(all_modules()) | NEVER


def home_of(modname: str, name: str) -> str:
    """The dotted path where ``modname.name`` is documented.

    A name defined in a public module is documented there (``ddr_escape.game.Game``). A name
    defined in a private module is documented on the public page that lists it: its own
    subpackage's (``ddr_escape.solution.solve``), else the first public module whose
    ``__all__`` holds it (``ddr_escape.EVADER_STRATEGIES``), else on its module's internal page.
    """
    module = importlib.import_module(modname)
    obj = getattr(module, name)
    if inspect.ismodule(obj):
        return obj.__name__
    home = defining_module(modname, name)
    if home is None:
        return f"{modname}.{name}"
    qualname = getattr(obj, "__qualname__", name) if (
        inspect.isclass(obj) or inspect.isroutine(obj)) else name
    if not is_private(home):
        return f"{home}.{qualname}"
    package = public_package(home)
    if _listed(package, name, obj):
        return f"{package}.{name}"
    for other in public_modules():
        if _listed(other, name, obj):
            return f"{other}.{name}"
    return f"{home}.{qualname}"


def _kind(obj) -> str:
    if inspect.isclass(obj):
        return "autoclass"
    if inspect.isroutine(obj):
        return "autofunction"
    return "autodata"


def _doc_comment(modname: str, name: str) -> list[str] | None:
    """The docstring or ``#:`` comment after ``name``'s assignment in ``modname``, if any."""
    try:
        return ModuleAnalyzer.for_module(modname).find_attr_docs().get(("", name))
    except Exception:  # noqa: BLE001 - no source: no doc comment
        return None


_BARE_ROLE = re.compile(r"(:[a-z]+:`)(~?)\.?([A-Za-z_]\w*)`")


def _qualify(lines: list[str], modname: str) -> list[str]:
    """A constant's doc comment, shown outside its module's context: its bare role targets
    (``:func:`sweep```, ``:data:`.X```), in full, as read in ``modname``."""
    module = importlib.import_module(modname)

    def sub(m: re.Match) -> str:
        if not hasattr(module, m.group(3)):
            return m.group(0)
        return f"{m.group(1)}{m.group(2) or '~'}{modname}.{m.group(3)}`"
    return [_BARE_ROLE.sub(sub, line) for line in lines]


def module_page(modname: str) -> str:
    """The reST of one module's API page (an internal module's page says it is internal)."""
    module = importlib.import_module(modname)
    title = f"``{modname}``"
    lines = [title, "=" * len(title), ""]
    if is_private(modname):
        lines += [f".. note:: Internal: may change in any release. Import the public names from "
                  f":mod:`{public_package(modname)}`.", ""]
    lines += [f".. automodule:: {modname}", "   :no-members:", ""]
    public = list(getattr(module, "__all__", []))
    own, reexported = [], []
    for name in public:
        home = home_of(modname, name)
        (own if home == f"{modname}.{name}" else reexported).append((name, home))
    if reexported:
        heading = "Documented elsewhere" if is_private(modname) else "Re-exported here"
        lines += [heading, "-" * len(heading), ""]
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
            if directive == "autodata":
                # the doc comment sits where the constant is assigned, maybe a private module
                source = defining_module(modname, name) or modname
                doc = _doc_comment(source, name) or _doc_comment(modname, name)
                # in full, outside automodule's current module (an empty :module:)
                lines += [f".. py:data:: {modname}.{name}", "   :module:"]
                if doc:
                    doc = _qualify(list(doc), source)
                    escape_bars(None, "data", name, obj, {}, doc)  # as autodoc's would be
                    lines += [""] + [f"   {d}" if d.strip() else "" for d in doc] + [""]
                else:  # a constant without a doc comment: its value
                    lines += [f"   :value: {obj!r}", ""]
                continue
            lines.append(f".. {directive}:: {modname}.{name}")
            if directive == "autoclass":
                lines += ["   :members:", "   :show-inheritance:"]
            lines.append("")
    return "\n".join(lines) + "\n"


def write_api(app: Sphinx) -> None:
    """Write ``api/generated/<module>.rst`` for every module and the index's two toctrees."""
    out = Path(app.srcdir) / "api" / "generated"
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    for modname in all_modules():
        (out / f"{modname}.rst").write_text(module_page(modname), encoding="utf-8")
    for page, title, modules in (("modules", "Modules", public_modules()),
                                 ("internals", "Internal modules", internal_modules())):
        toc = [title, "=" * len(title), ""]
        if page == "internals":
            toc += ["Private modules (a leading underscore): what the public names are built "
                    "from. They may change in any release; import from the public modules.", ""]
        toc += [".. toctree::", "   :maxdepth: 1", ""] + [f"   {m}" for m in modules]
        (out / f"{page}.rst").write_text("\n".join(toc) + "\n", encoding="utf-8")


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
    from ddr_escape.viz import write_paper_figures  # deferred: imports matplotlib

    write_paper_figures(out, "png", dpi=110)
    if done is not None:
        cache.mkdir(parents=True, exist_ok=True)
        for png in out.glob("*.png"):
            shutil.copy2(png, cache / png.name)
        done.write_text("the figures of this source are all here\n", encoding="utf-8")


def _home_of_object(owner, attr: str, obj, path: str) -> str:
    """The documented path of ``owner.attr`` (``owner`` a module or a class at ``path``)."""
    if inspect.ismodule(owner):
        if inspect.ismodule(obj):
            return obj.__name__
        if owner.__name__.split(".")[0] == PACKAGE and attr in vars(owner):
            return home_of(owner.__name__, attr)
        return f"{path}.{attr}"
    if inspect.isclass(owner) and (inspect.isroutine(obj) or hasattr(obj, "__wrapped__")):
        # a method: documented on the class that defines it
        qual = getattr(obj, "__qualname__", "")
        home = getattr(obj, "__module__", "") or ""
        if home.split(".")[0] == PACKAGE and "." in qual and home in _modules():
            cls_name, _, rest = qual.partition(".")
            cls = getattr(importlib.import_module(home), cls_name, None)
            if cls is owner:
                return f"{path}.{attr}"
            if inspect.isclass(cls):
                return f"{home_of(home, cls_name)}.{rest}"
    return f"{path}.{attr}"


def canonical(target: str) -> str | None:
    """The documented home of a dotted ``ddr_escape`` name, following imports, or None."""
    parts = target.split(".")
    for i in range(len(parts), 0, -1):
        modname = ".".join(parts[:i])
        try:
            with warnings.catch_warnings():  # an old path: its DeprecationWarning is not ours
                warnings.simplefilter("ignore", DeprecationWarning)
                obj = importlib.import_module(modname)
        except ImportError:
            continue
        path, owner = obj.__name__, obj
        for attr in parts[i:]:
            obj = getattr(owner, attr, None)
            if obj is None:
                return None
            path = _home_of_object(owner, attr, obj, path)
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
    # a docstring shown on a public page is read in its own module (a private one)
    where = re.search(r"docstring of ([\w.]+)", getattr(node, "source", None) or "")
    if where:
        parts = where.group(1).split(".")
        candidates += [".".join(parts[:i] + [target]) for i in range(len(parts) - 1, 0, -1)]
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


__all__ = ["canonical", "escape_bars", "home_of", "internal_modules", "module_page",
           "public_modules", "setup"]
