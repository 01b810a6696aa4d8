"""The documentation reads well and builds quietly: real Sphinx builds, a real kernel, Chromium.

* Code blocks are never cut off: a page built with the site's theme and stylesheet
  (docs/_static/ddr.css) is opened in headless Chromium at phone, laptop and desktop widths;
  no code block scrolls sideways and the end of a long line (its comment) is on screen. At
  1920 px the text column is wider than the theme's own 46em.
* ``sphinx -q`` prints nothing: with :func:`ddr_build.quiet_logging` the theme's
  accessible-pygments import leaves the root logger alone (without it, INFO lines appear).
* The notebooks' kernel starts without its warning about local TCP without encryption under
  :func:`ddr_build.quiet_kernel` (without it, the warning appears).
* The execution cache is outside site/, keyed on the library's source.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS / "_ext"))

import ddr_build  # noqa: E402  (docs/_ext)

CHROMIUM = "/usr/bin/chromium"
LONG = ("result = some_function_with_a_long_name(argument_one=1.0, argument_two=2.0, "
        "argument_three=3.0)  # THE-END-OF-THE-LINE")


def _build(tmp_path: Path, quiet: bool) -> tuple[Path, str]:
    src, out = tmp_path / "src", tmp_path / "html"
    src.mkdir(parents=True)
    ext = str(DOCS / "_ext")
    preamble = (f"import sys\nsys.path.insert(0, {ext!r})\nimport ddr_build\n"
                "ddr_build.quiet_logging()\n") if quiet else ""
    (src / "conf.py").write_text(preamble + textwrap.dedent(f"""
        html_theme = "furo"
        html_static_path = [{str(DOCS / "_static")!r}]
        html_css_files = ["ddr.css"]

        def setup(app):  # a third-party INFO message during the build, as matplotlib's
            import logging
            app.connect("build-finished", lambda app, exc:
                        logging.getLogger("matplotlib.mathtext").info("Substituting symbol T"))
        """), encoding="utf-8")
    (src / "index.rst").write_text(
        "A page\n======\n\nSome text.\n\n.. code-block:: python\n\n    " + LONG + "\n"
        "    x = 1\n", encoding="utf-8")
    done = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", str(src),
                           str(out)], capture_output=True, text=True, timeout=300,
                          cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    return out, done.stdout + done.stderr


def test_the_site_uses_the_stylesheet_and_the_cache():
    conf = (DOCS / "conf.py").read_text(encoding="utf-8")
    assert 'html_css_files = ["ddr.css"]' in conf and (DOCS / "_static" / "ddr.css").is_file()
    assert 'nb_execution_mode = "cache"' in conf
    assert "ddr_build.quiet_logging()" in conf and "ddr_build.quiet_kernel(" in conf


def test_the_notebook_cache_follows_the_library_source(tmp_path):
    src = tmp_path / "src"
    (src / "pkg").mkdir(parents=True)
    (src / "pkg" / "a.py").write_text("x = 1\n")
    cache = tmp_path / "cache"
    first = ddr_build.notebook_cache(cache, src)
    first.mkdir(parents=True)
    assert ddr_build.notebook_cache(cache, src) == first and first.is_dir()  # unchanged: hit
    (src / "pkg" / "a.py").write_text("x = 2\n")
    second = ddr_build.notebook_cache(cache, src)
    assert second != first and not first.exists()  # changed: a new cache, the old one gone
    assert "site" not in second.parts
    gallery = ddr_build.notebook_cache(cache, src, "gallery")  # a kind of its own
    gallery.mkdir()
    assert gallery.name.startswith("gallery-") and gallery.name[8:] == second.name[10:]
    assert ddr_build.notebook_cache(cache, src) == second and gallery.is_dir()


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> tuple[Path, str]:
    """The page built with the site's theme, stylesheet and quiet logging."""
    pytest.importorskip("furo")  # the docs extra
    return _build(tmp_path_factory.mktemp("site"), quiet=True)


def test_sphinx_q_prints_nothing_with_quiet_logging(tmp_path, site):
    _, noisy = _build(tmp_path / "plain", quiet=False)
    assert "INFO" in noisy  # the theme's import sets the root logger to INFO: the test can fail
    assert site[1].strip() == ""


def _kernel_stderr(tmp_path: Path, quiet: bool) -> str:
    code = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(DOCS / "_ext")!r})
        import ddr_build, nbformat, nbclient
        if {quiet!r}:
            ddr_build.quiet_kernel({str(tmp_path / "cache")!r})
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("print(6 * 7)")])
        nbclient.NotebookClient(nb, kernel_name="python3", timeout=120).execute()
        assert nb.cells[0].outputs[0]["text"] == "42\\n"
        """)
    env = {k: v for k, v in os.environ.items() if k != "IPYTHONDIR"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300, env=env, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    return done.stderr


def test_the_kernel_starts_without_its_tcp_warning(tmp_path):
    pytest.importorskip("nbclient")  # the docs extra
    assert "without encryption" in _kernel_stderr(tmp_path, quiet=False)  # it can fail
    # only the warning: under load the kernel's shutdown can race its control channel and
    # log tornado's "ZMQStream callback ... on non-socket", which is not ours to silence
    assert "without encryption" not in _kernel_stderr(tmp_path, quiet=True)


def test_code_blocks_are_not_cut_off(tmp_path, site):
    sync_api = pytest.importorskip("playwright.sync_api", reason="the test extra")
    if not Path(CHROMIUM).exists():
        pytest.skip(f"no Chromium at {CHROMIUM} (make test installs it)")
    out, _ = site
    seen = {}
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True,
                                     args=["--no-sandbox", "--disable-gpu"])
        for width in (390, 1280, 1920):  # phone, laptop, desktop
            page = browser.new_page(viewport={"width": width, "height": 900})
            page.goto((out / "index.html").as_uri())
            seen[width] = page.evaluate(MEASURE)
            page.screenshot(path=str(tmp_path / f"page-{width}.png"))
            page.close()
        browser.close()
    for width, (blocks, end, _) in seen.items():
        assert blocks and all(b["scroll"] <= b["client"] + 1 for b in blocks), (width, blocks)
        assert end is not None and end <= min(width, blocks[0]["right"]) + 1, (width, end)
    assert seen[1920][2] > 46 * 16 * 1.1 + 100  # wider than Furo's 46em (at its 110% size)


MEASURE = """() => {
    const blocks = Array.from(document.querySelectorAll('.highlight pre')).map(e => ({
        scroll: e.scrollWidth, client: e.clientWidth, right: e.getBoundingClientRect().right}));
    let end = null;
    const walker = document.createTreeWalker(document.querySelector('.highlight pre'),
                                             NodeFilter.SHOW_TEXT);
    let n;
    while ((n = walker.nextNode())) {
        const i = n.textContent.indexOf('THE-END-OF-THE-LINE');
        if (i >= 0) {
            const r = document.createRange();
            r.setStart(n, i); r.setEnd(n, i + 19);
            end = r.getBoundingClientRect().right;
            break;
        }
    }
    const content = document.querySelector('.content').getBoundingClientRect().width;
    return [blocks, end, content];
}"""


def test_multi_page_writes_its_mathematics_as_math():
    import re

    text = (DOCS / "multi.md").read_text(encoding="utf-8")
    assert text.count("$$") >= 12 and "$\\max_i V_i(p_i)$" in text
    prose = re.sub(r"\$\$.*?\$\$", "", text, flags=re.S)
    prose = re.sub(r"```.*?```", "", prose, flags=re.S)
    prose = re.sub(r"\$[^$\n]+\$|`[^`\n]*`", "", prose)
    # what plain-text mathematics looks like: x_i, <=, >=, powers, Greek letters
    plain = re.findall(r"\b[A-Za-z]_[A-Za-z0-9]\b|<=|>=|\w\^\w|[στανρπε√±]", prose)
    assert plain == [], plain[:10]
