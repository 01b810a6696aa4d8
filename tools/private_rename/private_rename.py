#!/usr/bin/env python3
"""Make ddr-escape's internal modules private (issue 21, item 5): ``pkg/mod.py`` -> ``pkg/_mod.py``.

Usage::

    python /work/helpers/private_rename.py CHECKOUT [--dry-run] [--ruff PATH] [--force]

Run it from anywhere with any Python >= 3.10 (standard library only; it never imports the
package). It

1. computes the modules to rename from the tree: every ``src/ddr_escape/**/*.py`` except the
   public ones (:data:`PUBLIC`: the package and every subpackage ``__init__``, ``game``,
   ``__main__``) and the ones whose name already starts with ``_``; the modules renamed by an
   earlier run (the ``RENAMED`` table of ``_compat.py``) are added, so a second run knows them;
2. ``git mv``-s each one to its private name;
3. rewrites every reference in the tracked files (src, tests, benchmarks, docs, ros2, Makefile,
   pyproject.toml, README.md; CHANGELOG.md is history and is left alone): dotted paths
   (``ddr_escape.sim.arcs``), relative imports (``from .arcs import``, ``from . import arcs`` ->
   ``from . import _arcs as arcs``, ``from ..sim.arcs import``), relative strings
   (``".arcs"`` in ``_PUBLIC``), entry points (``ddr_escape.envs.escape:EscapeEnv`` ->
   ``ddr_escape.envs:EscapeEnv`` when the name is public there), file paths (``sim/arcs.py``),
   partial paths in comments, strings and docs (``sim.arcs``); in the documentation (Markdown,
   notebooks, Sphinx roles in docstrings) a public name is written at its public home
   (``ddr_escape.sim.arcs.escape_many`` -> ``ddr_escape.sim.escape_many``);
4. writes the files that are not mechanical, from ``private_rename_files/`` next to this
   script: ``_compat.py`` (its finder also serves every renamed path, with one
   ``DeprecationWarning`` naming the new home), ``docs/_ext/ddr_docs.py`` (public names on the
   subpackage pages, private modules on internal pages), ``docs/api/index.md``,
   ``tests/test_private_modules.py``; a few exact patches of tests that build module names
   from pieces; a CHANGELOG bullet;
5. sorts the imports it changed (``ruff check --select I --fix``) and reports lines over 100.

Idempotent: a second run finds nothing to rename or rewrite and writes the same files. It prints
what it did; ``--dry-run`` prints it without changing anything.

What it cannot see (it says so where it can): module names built from pieces (f-strings,
``"kernel" + name``; the known ones are in :data:`PATCHES`, and a patch whose text changed is
reported), bare module names in prose (``the arcs module``), and the CHANGELOG's history. A
templated file that someone changed since this script was written stops the run (``--force``
overwrites it). After the run, fill numba's cache again (``ddr-escape kernel --build``): its
cache files are named by the module files, so the renamed ones start cold.
"""

from __future__ import annotations

import argparse
import ast
import hashlib
import io
import re
import shutil
import subprocess
import sys
import time
import tokenize
from pathlib import Path

PKG = "ddr_escape"
FILES = Path(__file__).resolve().parent / "private_rename_files"

PUBLIC = {"ddr_escape.game", "ddr_escape.__main__"}
"""Modules that stay public besides the package, every subpackage and the ``_`` ones.

``game``: the front door (``ddr_escape.Game``'s home, documented as such). ``__main__``:
``python -m ddr_escape``. ``_version`` is private already (pyproject.toml reads it)."""

TEXT_SUFFIXES = (".py", ".md", ".ipynb", ".toml", ".cfg", ".yaml", ".yml", ".rst", ".txt",
                 ".json", ".xml")
TEXT_NAMES = ("Makefile",)
HISTORY = {"CHANGELOG.md"}
"""Files never rewritten (history); the CHANGELOG only gets its new bullet."""

TEMPLATES = {
    "src/ddr_escape/_compat.py": "src/ddr_escape/_compat.py",
    "docs/_ext/ddr_docs.py": "docs/_ext/ddr_docs.py",
    "docs/api/index.md": "docs/api/index.md",
    "tests/test_private_modules.py": "tests/test_private_modules.py",
}
"""Target -> template under private_rename_files/ (the _compat one has two generated tables)."""

ROLE = re.compile(r"(?P<pre>(?::(?:py:)?[a-z]+:|\{(?:py:)?[a-z]+\})`)(?P<body>[^`\n]+)`")
ABS = re.compile(r"(?<![\w.])ddr_escape((?:\.[A-Za-z_]\w*)+)")
FROM_IMPORT = re.compile(
    r"\bfrom[ \t]+(?P<mod>\.+[\w.]*|ddr_escape(?:\.\w+)*)[ \t]+import[ \t]+"
    r"(?P<names>\([^)]*\)|[^\n#\"'\\)]*)")
IMPORT_NAME = re.compile(r"(?P<name>[A-Za-z_]\w*)(?P<alias>\s+as\s+\w+)?")


# ---------------------------------------------------------------------- the tree
def run(cmd: list[str], cwd: Path, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=check)


def dotted(src: Path, path: Path) -> str:
    parts = list(path.relative_to(src).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def private_name(old: str) -> str:
    head, _, last = old.rpartition(".")
    return f"{head}._{last}"


def read_renamed(compat: Path) -> list[str]:
    """The ``RENAMED`` table of an already rewritten ``_compat.py`` (old paths, no package)."""
    if not compat.is_file():
        return []
    for node in ast.parse(compat.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.AnnAssign | ast.Assign):
            targets = [node.target] if isinstance(node, ast.AnnAssign) else node.targets
            if any(isinstance(t, ast.Name) and t.id == "RENAMED" for t in targets):
                return list(ast.literal_eval(node.value))
    return []


def read_moved(compat: Path) -> dict:
    for node in ast.parse(compat.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.AnnAssign) and getattr(node.target, "id", "") == "MOVED":
            return ast.literal_eval(node.value)
        if isinstance(node, ast.Assign) and any(getattr(t, "id", "") == "MOVED"
                                                for t in node.targets):
            return ast.literal_eval(node.value)
    raise SystemExit(f"no MOVED table in {compat}")


def to_rename(src: Path) -> dict[str, Path]:
    """Old dotted name -> file, for every module to make private now."""
    found = {}
    for path in sorted((src / PKG).rglob("*.py")):
        if "__pycache__" in path.parts or path.name == "__init__.py":
            continue
        name = dotted(src, path)
        if name in PUBLIC or any(p.startswith("_") for p in name.split(".")):
            continue
        found[name] = path
    return found


def public_homes(src: Path, table: dict[str, str]) -> dict[tuple[str, str], str]:
    """(public package, name) -> the (new) module that defines it, read from each ``__init__``."""
    homes: dict[tuple[str, str], str] = {}
    for init in sorted((src / PKG).rglob("__init__.py")):
        package = dotted(src, init)
        tree = ast.parse(init.read_text(encoding="utf-8"))
        listed: set[str] | None = None
        found: dict[str, str] = {}
        for node in tree.body:
            if isinstance(node, ast.ImportFrom) and node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
                for alias in node.names:
                    found[alias.asname or alias.name] = mod
            value = getattr(node, "value", None)
            targets = ([node.target] if isinstance(node, ast.AnnAssign)
                       else getattr(node, "targets", []))
            names = {getattr(t, "id", None) for t in targets}
            if "_PUBLIC" in names and isinstance(value, ast.Dict):
                for k, v in zip(value.keys, value.values, strict=True):
                    rel = ast.literal_eval(v)
                    level = len(rel) - len(rel.lstrip("."))
                    base = package.split(".")[: len(package.split(".")) - level + 1]
                    found[ast.literal_eval(k)] = ".".join(base + [rel.lstrip(".")])
            if "__all__" in names and isinstance(value, ast.List):
                listed = {ast.literal_eval(e) for e in value.elts}
        for name, mod in found.items():
            if listed is None or name in listed:
                homes[(package, name)] = table.get(mod, mod)
    return homes


def reexports(src: Path, table: dict[str, str]) -> dict[tuple[str, str], tuple[str, str]]:
    """(module, name) -> (module, name) it is imported from, for every top-level ``from``
    import of the package's modules (new names), so that a re-export can be traced home."""
    found = {}
    for path in sorted((src / PKG).rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        name = dotted(src, path)
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        module = table.get(name, name)
        try:
            tree = ast.parse(path.read_text(encoding="utf-8"))
        except SyntaxError:
            continue
        for node in tree.body:
            if not isinstance(node, ast.ImportFrom):
                continue
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            elif (node.module or "").split(".")[0] == PKG:
                source = node.module
            else:
                continue
            for alias in node.names:
                found[(module, alias.asname or alias.name)] = (table.get(source, source),
                                                               alias.name)
    return found


def toplevel_names(src: Path, table: dict[str, str]) -> dict[str, set[str]]:
    """(new) module -> the names it binds at the top level (defs, classes, assignments, imports)."""
    found: dict[str, set[str]] = {}
    for path in sorted((src / PKG).rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        name = dotted(src, path)
        try:
            tree = ast.parse(path.read_text(encoding="utf-8"))
        except SyntaxError:
            continue
        names: set[str] = set()
        for node in tree.body:
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                names.add(node.name)
            elif isinstance(node, ast.Assign | ast.AnnAssign):
                for target in node.targets if isinstance(node, ast.Assign) else [node.target]:
                    names |= {n.id for n in ast.walk(target) if isinstance(n, ast.Name)}
            elif isinstance(node, ast.Import | ast.ImportFrom):
                names |= {(a.asname or a.name).split(".")[0] for a in node.names}
        found[table.get(name, name)] = names
    return found


def realign(old: str, new: str) -> str:
    """Keep the columns of a docstring's simple tables: after a longer cell, the next column
    starts where it did (the gap of spaces shrinks, to two at least)."""
    old_lines, new_lines = old.split("\n"), new.split("\n")
    if len(old_lines) != len(new_lines):
        return new
    out = []
    for a, b in zip(old_lines, new_lines, strict=True):
        pa, pb = re.split(r"( {2,})", a), re.split(r"( {2,})", b)
        if a == b or len(pa) != len(pb) or len(pa) < 3:
            out.append(b)
            continue
        starts, col = [], 0
        for piece in pa:
            starts.append(col)
            col += len(piece)
        line = ""
        for i, piece in enumerate(pb):
            if i % 2 and i + 1 < len(pb) and piece.strip() == "" and pa[i].strip() == "":
                piece = " " * max(2, starts[i + 1] - len(line))
            line += piece
        out.append(line)
    return "\n".join(out)


# ---------------------------------------------------------------------- rewriting
class Rewriter:
    """The rules, over one table ``old dotted -> new dotted``."""

    def __init__(self, table: dict[str, str], homes: dict[tuple[str, str], str],
                 imported: dict[tuple[str, str], tuple[str, str]] | None = None,
                 toplevel: dict[str, set[str]] | None = None) -> None:
        self.table = table
        self.toplevel = toplevel or {}
        self.homes = homes
        self.imported = imported or {}
        self.subs = sorted({old.split(".")[1] for old in table if old.count(".") >= 2})
        self.collisions = {old for old in table
                           if (old.rpartition(".")[0], old.rpartition(".")[2]) in homes}
        # partial paths: "sim.arcs" for ddr_escape.sim.arcs (one level below a subpackage)
        rel = sorted((old.split(".", 1)[1] for old in table), key=len, reverse=True)
        self.partial = re.compile(
            r"(?<![\w.\-/])(" + "|".join(re.escape(r) for r in rel) + r")(?![\w])") if rel else None
        self.path = re.compile(
            r"(?<![\w.])(?<!tests/)(?P<p>(?:ddr_escape/)?(?:" + "|".join(self.subs) + r"))/"
            r"(?P<m>[A-Za-z]\w*)\.py\b") if self.subs else None
        self.join = re.compile(
            r"(?P<p>[\"'](?:" + "|".join(self.subs) + r")[\"']\s*/\s*[\"'])(?P<m>[A-Za-z]\w*)"
            r"(?P<s>\.py[\"'])") if self.subs else None

    # -- helpers
    def _split(self, full: str) -> tuple[str, str] | None:
        """(old module, rest) for a dotted ``ddr_escape...`` name that starts with an old module."""
        parts = full.split(".")
        for i in range(len(parts), 1, -1):
            head = ".".join(parts[:i])
            if head in self.table:
                return head, ".".join(parts[i:])
        return None

    def origin(self, module: str, name: str) -> tuple[str, str]:
        """Where ``module.name`` is defined, following re-exports (at most 20 steps)."""
        for _ in range(20):
            nxt = self.imported.get((module, name))
            if nxt is None:
                break
            module, name = nxt
        return module, name

    def is_home(self, pkg: str, name: str, module: str) -> bool:
        """Whether ``pkg.name`` (a public name) is the object ``module.name``."""
        home = self.homes.get((pkg, name))
        return home is not None and self.origin(home, name) == self.origin(module, name)

    def public_of(self, full: str) -> str | None:
        """``ddr_escape.sim.arcs.escape_many[.x]`` -> ``ddr_escape.sim.escape_many[.x]``."""
        split = self._split(full)
        if split is None or not split[1]:
            return None
        old, rest = split
        new = self.table[old]
        name, _, tail = rest.partition(".")
        package = old.rpartition(".")[0]
        for pkg in (package, PKG):
            if self.is_home(pkg, name, new):
                return f"{pkg}.{name}" + (f".{tail}" if tail else "")
        return None

    def mechanical(self, full: str) -> str:
        split = self._split(full)
        if split is None:
            return full
        old, rest = split
        return self.table[old] + (f".{rest}" if rest else "")

    # -- rules
    def absolute(self, text: str, public: bool) -> str:
        def sub(m: re.Match) -> str:
            full = m.group(0)
            split = self._split(full)
            if split is None:
                return full
            if split[0] in self.collisions and not split[1]:
                after = text[m.end():m.end() + 1]
                before = text[max(0, m.start() - 7):m.start()]
                if after not in (".", ":") and not re.search(r"(import|from)\s$", before):
                    return full  # the public name of the same spelling, not the module
            if public:
                pub = self.public_of(full)
                if pub is not None:
                    return pub
            return self.mechanical(full)
        return ABS.sub(sub, text)

    def entry_points(self, text: str) -> str:
        def sub(m: re.Match) -> str:
            split = self._split(m.group(1))
            if split is None or split[1]:
                return m.group(0)
            pkg = split[0].rpartition(".")[0]
            if self.is_home(pkg, m.group(2), self.table[split[0]]):
                return f"{pkg}:{m.group(2)}"
            return f"{self.table[split[0]]}:{m.group(2)}"
        return re.sub(r"(?<![\w.])(ddr_escape(?:\.\w+)+):([A-Za-z_]\w*)", sub, text)

    def partials(self, text: str, public: bool) -> str:
        if self.partial is None:
            return text

        def sub(m: re.Match) -> str:
            old = f"{PKG}.{m.group(1)}"
            tail = re.match(r"\.([A-Za-z_]\w*)", text[m.end():])
            if public and tail:
                pub = self.public_of(f"{old}.{tail.group(1)}")
                # drop the module; the name follows in the text
                if pub is not None and pub.count(".") >= 2:
                    return pub.split(".", 1)[1].rpartition(".")[0]
            return self.table[old].split(".", 1)[1]
        return self.partial.sub(sub, text)

    def paths(self, text: str) -> str:
        if self.path is None:
            return text

        def sub(m: re.Match) -> str:
            sub_ = m.group("p").rpartition("/")[2]
            if f"{PKG}.{sub_}.{m.group('m')}" in self.table:
                return f"{m.group('p')}/_{m.group('m')}.py"
            return m.group(0)

        def join(m: re.Match) -> str:
            sub_ = m.group("p").strip("\"' /")
            if f"{PKG}.{sub_}.{m.group('m')}" in self.table:
                return f"{m.group('p')}_{m.group('m')}{m.group('s')}"
            return m.group(0)
        return self.join.sub(join, self.path.sub(sub, text))

    def imports(self, text: str, package: str | None) -> str:
        """``from X import names``: relative module paths, and modules among the names."""
        def base_of(mod: str) -> list[str]:
            if not mod.startswith("."):
                return [mod]
            level = len(mod) - len(mod.lstrip("."))
            rest = mod.lstrip(".")
            if package is not None:
                parts = package.split(".")
                return [".".join(parts[: len(parts) - level + 1] + ([rest] if rest else []))]
            # a string in a test: the package is unknown; level 2 is the top package
            if level == 2:
                return [".".join([PKG] + ([rest] if rest else []))]
            return [".".join([PKG, s] + ([rest] if rest else [])) for s in self.subs]

        def sub(m: re.Match) -> str:
            mod, names = m.group("mod"), m.group("names")
            candidates = base_of(mod)
            new_mod = mod
            if mod.startswith(".") and mod.lstrip("."):
                hits = [c for c in candidates if self._split(c)]
                if len(hits) == 1:
                    old, rest = self._split(hits[0])
                    new_full = self.table[old] + (f".{rest}" if rest else "")
                    dots = mod[: len(mod) - len(mod.lstrip("."))]
                    keep = len(hits[0].split(".")) - len(mod.lstrip(".").split("."))
                    new_mod = dots + ".".join(new_full.split(".")[keep:])
            # modules among the imported names
            bases = [c for c in candidates
                     if any(f"{c}.{n.group('name')}" in self.table
                            for n in IMPORT_NAME.finditer(names))]
            new_names = names
            if len(bases) == 1:
                base = bases[0]

                def name(n: re.Match) -> str:
                    if n.group("name") in ("as", "import"):
                        return n.group(0)
                    full = f"{base}.{n.group('name')}"
                    if full not in self.table:
                        return n.group(0)
                    last = self.table[full].rpartition(".")[2]
                    return last + (n.group("alias") or f" as {n.group('name')}")
                new_names = IMPORT_NAME.sub(name, names)
            start = m.group(0)[: m.start("mod") - m.start()]
            middle = m.group(0)[m.end("mod") - m.start(): m.start("names") - m.start()]
            return start + new_mod + middle + new_names
        return FROM_IMPORT.sub(sub, text)

    def public_from(self, text: str) -> str:
        """Docs: ``from ddr_escape.sim.arcs import a, b`` -> ``from ddr_escape.sim import a, b``
        when every name is public there."""
        def sub(m: re.Match) -> str:
            split = self._split(m.group(1))
            if split is None or split[1]:
                return m.group(0)
            pkg = split[0].rpartition(".")[0]
            names = [n.strip().split(" as ")[0] for n in m.group(2).split(",")]
            if all(self.is_home(pkg, n, self.table[split[0]]) for n in names):
                return f"from {pkg} import {m.group(2)}"
            return m.group(0)
        return re.sub(r"\bfrom (ddr_escape(?:\.\w+)+) import ([\w ,]+)", sub, text)

    def roles(self, text: str, package: str | None) -> str:
        def sub(m: re.Match) -> str:
            body = m.group("body")
            body = self.absolute(body, public=True)
            body = self.partials(body, public=True)
            if package is not None:  # a relative role target in a docstring: ".arcs", "~.arcs"
                def rel(r: re.Match) -> str:
                    first = r.group(2)
                    parts = package.split(".")
                    for i in range(len(parts), 0, -1):
                        full = ".".join(parts[:i] + [first])
                        if full in self.table:
                            return r.group(1) + self.table[full].rpartition(".")[2]
                    return r.group(0)
                body = re.sub(r"((?:^|<)~?\.)([A-Za-z]\w*)", rel, body)
            return m.group("pre") + body + "`"
        return ROLE.sub(sub, text)

    def split_commented_imports(self, text: str, package: str | None) -> str:
        """``from . import a, b  # deferred: ...`` with a module among the names: one
        statement per name, each with the comment (ruff would split the ``as`` imports and
        leave the comment on one; the layout test reads it on each local import)."""
        out = []
        for line in text.splitlines(keepends=True):
            m = re.match(r"^(\s*from\s+\S+\s+import\s+)([\w ,]+?)(\s+#.*)$", line.rstrip("\n"))
            if m and "," in m.group(2) and (self.imports(line, package).count(" as ")
                                            > line.count(" as ")):
                names = [n.strip() for n in m.group(2).split(",") if n.strip()]
                out += [f"{m.group(1)}{n}{m.group(3)}\n" for n in names]
                continue
            out.append(line)
        return "".join(out)

    # -- a whole file
    def python(self, text: str, package: str | None) -> str:
        text = self.split_commented_imports(text, package)
        text = self.roles(text, package)
        text = self.entry_points(text)
        text = self.imports(text, package)
        text = self.absolute(text, public=False)
        text = self.paths(text)
        if package is not None:  # relative strings of a module: "._arcs" in _PUBLIC
            def rel(m: re.Match) -> str:
                value = m.group(2)
                level = len(value) - len(value.lstrip("."))
                parts = package.split(".")
                full = ".".join(parts[: len(parts) - level + 1] + [value.lstrip(".")])
                split = self._split(full)
                if split is None:
                    return m.group(0)
                new = self.mechanical(full)
                return m.group(1) + value[:level] + ".".join(
                    new.split(".")[len(parts) - level + 1:]) + m.group(1)
            text = re.sub(r"([\"'])(\.+[A-Za-z_][\w.]*)\1", rel, text)
        return self.long_imports(self.python_tokens(text, package))

    @staticmethod
    def long_imports(text: str) -> str:
        """An import line made longer than 100 (a longer path, an ``as``): its comment goes on
        the line above (where the layout test reads "deferred" too), before ruff wraps it."""
        out = []
        for line in text.splitlines(keepends=True):
            m = re.match(r"^(\s*)((?:from|import)\s.*?)\s+(#.*)$", line.rstrip("\n"))
            if m and len(line.rstrip("\n")) > 100:
                out.append(f"{m.group(1)}{m.group(3)}\n")
                line = f"{m.group(1)}{m.group(2)}\n"
            out.append(line)
        return "".join(out)

    def siblings(self, text: str, package: str) -> str:
        """``kernel.fold_one`` in a module of ``ddr_escape.solution``: a sibling module's name
        (one that binds the attribute), written relative to the package."""
        def sub(m: re.Match) -> str:
            old = f"{package}.{m.group(1)}"
            if old not in self.table or m.group(2) not in self.toplevel.get(self.table[old], ()):
                return m.group(0)
            return f"{self.table[old].rpartition('.')[2]}.{m.group(2)}"
        return re.sub(r"(?<![\w.])([a-z]\w*)\.([A-Za-z_]\w*)", sub, text)

    def python_tokens(self, text: str, package: str | None = None) -> str:
        """Partial paths (``sim.arcs``; ``arcs.x`` inside the package) in comments and strings."""
        try:
            tokens = list(tokenize.generate_tokens(io.StringIO(text).readline))
        except (tokenize.TokenError, SyntaxError):
            return text
        lines = text.splitlines(keepends=True)
        offsets = [0]
        for line in lines:
            offsets.append(offsets[-1] + len(line))
        edits = []
        for tok in tokens:
            if tok.type in (tokenize.COMMENT, tokenize.STRING):
                def text_of(s: str) -> str:
                    s = self.partials(s, public=False)
                    return self.siblings(s, package) if package is not None else s
                prefix = re.match(r"[A-Za-z]*", tok.string).group(0).lower()
                if tok.type == tokenize.STRING and "f" in prefix:  # not the code in {...}
                    pieces = re.split(r"(\{[^{}]*\})", tok.string)
                    new = "".join(p if k % 2 else text_of(p) for k, p in enumerate(pieces))
                else:
                    new = text_of(tok.string)
                if new != tok.string:
                    new = realign(tok.string, new)
                    start = offsets[tok.start[0] - 1] + tok.start[1]
                    end = offsets[tok.end[0] - 1] + tok.end[1]
                    edits.append((start, end, new))
        for start, end, new in reversed(edits):
            text = text[:start] + new + text[end:]
        return text

    def doc(self, text: str) -> str:
        text = self.roles(text, None)
        text = self.public_from(text)
        text = self.entry_points(text)
        text = self.imports(text, None)
        text = self.absolute(text, public=True)
        text = self.paths(text)
        return self.partials(text, public=True)

    def config(self, text: str) -> str:
        text = self.entry_points(text)
        text = self.absolute(text, public=False)
        return self.paths(text)


# ---------------------------------------------------------------------- the fixed files
PATCHES: list[tuple[str, str, str]] = [
    # (file, old text, new text): module names built from pieces, which no rule can see
    ("tests/test_package.py",
     '{f"ddr_escape.cli.{m}" for m in ("demo", "play", "draw", "study", "explore")}',
     '{f"ddr_escape.cli._{m}" for m in ("demo", "play", "draw", "study", "explore")}'),
    ("tests/cli/test_cli_kernel.py",  # numba names its cache files by the module's file
     'assert {"kernel", "kernels"} <= cached, cached',
     'assert {"_kernel", "_kernels"} <= cached, cached'),
    ("tests/solution/test_twins.py",  # the names of TWINS, built from pieces
     '{f"kernel_rotation.{n}" if n in kernel_rotation.__all__ else f"kernel.{n}"',
     '{f"_kernel_rotation.{n}" if n in kernel_rotation.__all__ else f"_kernel.{n}"'),
    # lines that the rename makes longer than 100 characters
    ("src/ddr_escape/solution/_compiled.py",
     '"""The compiled :func:`~ddr_escape.solution._kernel.value_many`, or None (``states``: '
     'unused)."""',
     '"""The compiled :func:`~ddr_escape.solution._kernel.value_many` or None (``states``: '
     'unused)."""'),
    ("tests/test_layout.py",
     'plant(copy / "model" / "_validation.py", "from . import _parameters as parameters")'
     '  # which uses validation',
     '# parameters uses validation\n'
     '    plant(copy / "model" / "_validation.py", "from . import _parameters as parameters")'),
    ("tests/test_layout.py",
     'plant(copy / "web" / "_server.py", "def _c():\\n    from ..viz import _figures as figures'
     '  # deferred\\n")',
     'plant(copy / "web" / "_server.py",\n'
     '          "def _c():\\n    from ..viz import _figures as figures  # deferred\\n")'),
    ("tests/test_docs.py",
     'assert ddr_docs.home_of("ddr_escape", "solve") == "ddr_escape.solution._value.solve"',
     'assert ddr_docs.home_of("ddr_escape", "solve") == "ddr_escape.solution.solve"'),
]

CHANGELOG_MARK = "internal modules are private"
CHANGELOG_BULLET = """\
- The public API is curated: internal modules are private (a leading underscore,
  `ddr_escape.sim._arcs`); what is public is the package, `ddr_escape.game`, each subpackage
  and the one list of names in each subpackage's `__all__` (docs/api/index.md). The old module
  paths (`import ddr_escape.sim.arcs`, pickles that name them) still work: the same module,
  with one `DeprecationWarning` naming the new home; they go in the release after 0.3. The API
  pages document each public name once, on its subpackage's page; the private modules have
  pages of their own, marked internal (tests/test_private_modules.py holds the rules).
"""


def render_compat(template: str, moved: dict, renamed: list[str]) -> str:
    lines = ["MOVED: dict[str, str | tuple[str, ...]] = {"]
    for key in sorted(moved):
        value = moved[key]
        if isinstance(value, str):
            lines.append(f"    {key!r}: {value!r},".replace("'", '"'))
        else:
            lines.append(f"    {key!r}: (".replace("'", '"'))
            lines.append("        " + ", ".join(f'"{v}"' for v in value))
            lines.append("    ),")
    lines.append("}")
    moved_text = "\n".join(lines)
    renamed_text = "RENAMED: tuple[str, ...] = (\n" + "".join(
        f'    "{r}",\n' for r in sorted(renamed)) + ")"
    return template.replace("@MOVED@", moved_text).replace("@RENAMED@", renamed_text)


def digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkout", type=Path)
    ap.add_argument("--dry-run", action="store_true", help="say what would change; change nothing")
    ap.add_argument("--ruff", default=None, help="ruff executable (default: found on PATH or "
                    "beside this Python, else /work/main/.venv/bin/ruff)")
    ap.add_argument("--force", action="store_true",
                    help="overwrite a templated file that differs from the version it was made for")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    root = args.checkout.resolve()
    src = root / "src"
    compat = src / PKG / "_compat.py"
    if not (src / PKG / "__init__.py").is_file():
        raise SystemExit(f"{root} is not a ddr-escape checkout")
    dry = args.dry_run
    say = print

    # 1. what to rename
    earlier = []
    for r in read_renamed(compat):
        new = src / (private_name(f"{PKG}.{r}").replace(".", "/") + ".py")
        if new.is_file() or (src / PKG / (r.replace(".", "/") + ".py")).is_file():
            earlier.append(f"{PKG}.{r}")
        else:
            say(f"  note: {PKG}.{r} was renamed by an earlier run but its module is gone: "
                "dropped from RENAMED")
    now = to_rename(src)
    table = {old: private_name(old) for old in sorted(set(earlier) | set(now))}
    say(f"public modules kept: the package, every subpackage, {', '.join(sorted(PUBLIC))}, "
        "and the ones already named with a leading underscore")
    say(f"{len(now)} module(s) to rename now, {len(earlier)} renamed by an earlier run")

    # templated files: refuse to overwrite one that someone else changed meanwhile
    manifest = {}
    for line in (FILES / "ORIGINALS.sha256").read_text(encoding="utf-8").splitlines():
        h, name = line.split(None, 1)
        manifest.setdefault(name, set()).add(h)
    blocked = []
    for target, template in TEMPLATES.items():
        path = root / target
        if not path.exists():
            continue
        text = path.read_text(encoding="utf-8")
        if digest(text) in manifest.get(target, set()):
            continue
        if target == "src/ddr_escape/_compat.py" and "RENAMED" in text:
            continue  # written by an earlier run
        if target != "src/ddr_escape/_compat.py" and text == (FILES / template).read_text(
                encoding="utf-8"):
            continue
        blocked.append(target)
    if blocked and not args.force:
        for b in blocked:
            say(f"STOP: {b} differs from the version this script was written against; merge "
                f"its changes into {FILES / TEMPLATES[b]} (and its sha256 into ORIGINALS.sha256), "
                "or run with --force to overwrite it")
        return 2

    # 2. git mv
    moved_files = 0
    for path in now.values():
        dest = path.with_name("_" + path.name)
        if dest.exists():
            raise SystemExit(f"both {path} and {dest} exist: resolve by hand")
        say(f"  git mv {path.relative_to(root)} -> {dest.name}")
        if not dry:
            run(["git", "mv", str(path.relative_to(root)), str(dest.relative_to(root))], root)
        moved_files += 1

    # 3. rewrite references
    homes = public_homes(src, table)
    rw = Rewriter(table, homes, reexports(src, table), toplevel_names(src, table))
    for c in sorted(rw.collisions):
        say(f"  note: {c} is also a public name of its package; a bare reference to it is left "
            "alone (the name), a module use (import, attribute) is rewritten")
    listed = run(["git", "ls-files", "-z"], root).stdout.split("\0")
    if dry:  # the files are not moved: read them at their old place
        listed = [f for f in listed if f]
    changed: list[str] = []
    py_changed: list[Path] = []
    for rel in sorted(f for f in listed if f):
        if rel in HISTORY or rel in TEMPLATES or rel.startswith("src/ddr_escape/_compat"):
            continue
        path = root / rel
        if not (rel.endswith(TEXT_SUFFIXES) or Path(rel).name in TEXT_NAMES) or not path.is_file():
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        if rel.endswith(".py"):
            package = None
            if rel.startswith(f"src/{PKG}/"):
                name = dotted(src, path)
                package = name if path.name == "__init__.py" else name.rpartition(".")[0]
            new = rw.python(text, package)
        elif rel.endswith((".md", ".ipynb", ".rst", ".txt")):
            new = rw.doc(text)
        else:
            new = rw.config(text)
        if new != text:
            changed.append(rel)
            if not dry:
                path.write_text(new, encoding="utf-8")
            if rel.endswith(".py"):
                py_changed.append(path)
    say(f"rewrote references in {len(changed)} file(s)")
    for rel in changed:
        say(f"  {rel}")

    # 4. the fixed files
    renamed = sorted(old.split(".", 1)[1] for old in table)
    moved = read_moved(compat)
    new_moved = {}
    for key, value in moved.items():
        targets = (value,) if isinstance(value, str) else value
        targets = tuple(table.get(f"{PKG}.{t}", f"{PKG}.{t}").split(".", 1)[1] for t in targets)
        new_moved[key] = targets[0] if isinstance(value, str) else targets
    for target, template in TEMPLATES.items():
        text = (FILES / template).read_text(encoding="utf-8")
        if target == "src/ddr_escape/_compat.py":
            text = render_compat(text, new_moved, renamed)
        path = root / target
        old = path.read_text(encoding="utf-8") if path.exists() else None
        if old != text:
            say(f"wrote {target}")
            if not dry:
                path.write_text(text, encoding="utf-8")
                if old is None:
                    run(["git", "add", target], root)
            if target.endswith(".py"):
                py_changed.append(path)
    for target, before, after in PATCHES:
        path = root / target
        text = path.read_text(encoding="utf-8") if path.is_file() else ""
        if before in text:
            say(f"patched {target}: {after[:70]}...")
            if not dry:
                path.write_text(text.replace(before, after), encoding="utf-8")
        elif after not in text:
            say(f"NOTE: patch of {target} not applied (its text changed): {before[:60]}...")
    changelog = root / "CHANGELOG.md"
    log = changelog.read_text(encoding="utf-8")
    if CHANGELOG_MARK not in log:
        heading = re.search(r"^### [^\n]*\(issue 21\)[^\n]*\n\n", log, re.M)
        if heading is None:
            top = re.search(r"^## [^\n]*\n\n", log, re.M)
            at = top.end()
            insert = "### The public API (issue 21)\n\n" + CHANGELOG_BULLET + "\n"
        else:
            at, insert = heading.end(), CHANGELOG_BULLET
        say("added the CHANGELOG bullet")
        if not dry:
            changelog.write_text(log[:at] + insert + log[at:], encoding="utf-8")

    # 5. imports sorted, long lines reported
    ruff = args.ruff or shutil.which("ruff") or str(Path(sys.executable).with_name("ruff"))
    if not Path(ruff).exists() and shutil.which(ruff) is None:
        ruff = "/work/main/.venv/bin/ruff"
    py_changed = sorted({p for p in py_changed if p.exists()})
    if py_changed and not dry:
        if Path(ruff).exists() or shutil.which(ruff):
            rel = [str(p.relative_to(root)) for p in py_changed]
            done = run([ruff, "check", "--select", "I", "--fix", "--quiet", *rel], root,
                       check=False)
            if done.returncode:
                say("ruff --select I: " + (done.stdout + done.stderr).strip())
            long = run([ruff, "check", "--select", "E501", "--quiet", *rel], root, check=False)
            if long.stdout.strip():
                say("lines over the limit (wrap them by hand):\n" + long.stdout.strip())
        else:
            say("ruff not found: run `ruff check --select I --fix` on the changed files")
    say(f"done in {time.perf_counter() - t0:.1f} s: {moved_files} module(s) renamed, "
        f"{len(changed)} file(s) rewritten{' (dry run: nothing changed)' if dry else ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
