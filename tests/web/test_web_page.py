"""The explorer's page in a real headless Chromium (the system's, driven by Playwright).

Each test opens the page from the real server on a free loopback port and checks
what a user sees against the library: ``#value`` equals ``Game.value`` to the
digits shown, ``#region`` the library's region; clicks, drags, invalid
parameters, the strategies, the animation controls. Every test also checks that
the page asked nothing of any other host and logged no error.

Screenshots are written to ``$DDR_ESCAPE_ARTIFACTS/explorer`` (default: pytest's
temporary directory).
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from urllib.parse import parse_qs, urlsplit

import pytest

from ddr_escape import Game
from ddr_escape.analysis._section7 import paper_initial_reduced
from ddr_escape.model._frames import reduced_to_realistic
from ddr_escape.sim._simulator import simulate
from ddr_escape.solution._value import Region
from ddr_escape.web import _api as web_api
from ddr_escape.web import serve_in_thread
from ddr_escape.web._api import play_horizon

sync_api = pytest.importorskip("playwright.sync_api", reason="the 'test' extra installs playwright")

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]
PAPER_LINK = "?x=1.7&y=0.3&evader_speed=1&pursuer_speed=0.6&half_axle=1&detection_radius=2"


@pytest.fixture(scope="module")
def server():
    srv, thread = serve_in_thread("127.0.0.1", 0)
    yield srv
    srv.shutdown()
    srv.server_close()
    thread.join(timeout=10)


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    if not Path(CHROMIUM).exists():
        pytest.skip(f"no Chromium at {CHROMIUM}: install it with 'apt-get install -y chromium' "
                    "(make test does)")
    pw = sync_api.sync_playwright().start()
    context = pw.chromium.launch_persistent_context(
        str(tmp_path_factory.mktemp("chromium-profile")),
        executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True,
        viewport={"width": 1400, "height": 900},
    )
    yield context
    context.close()
    pw.stop()


@pytest.fixture(scope="module")
def artifacts(tmp_path_factory) -> Path:
    root = os.environ.get("DDR_ESCAPE_ARTIFACTS")
    out = Path(root) / "explorer" if root else tmp_path_factory.mktemp("explorer")
    out.mkdir(parents=True, exist_ok=True)
    return out


class Page:
    """A browser tab on the explorer, with what it requested and the errors it logged."""

    def __init__(self, tab, base: str) -> None:
        self.tab = tab
        self.base = base
        self.requests: list[str] = []
        self.errors: list[str] = []
        tab.on("request", lambda r: self.requests.append(r.url))
        tab.on("pageerror", lambda e: self.errors.append(f"page error: {e}"))
        tab.on("console", self._console)

    def _console(self, message) -> None:
        # a refused request (4xx) is logged by Chromium itself; the page's own errors are not
        if message.type == "error" and "Failed to load resource" not in message.text:
            self.errors.append(message.text)

    def open(self, query: str = "") -> None:
        self.tab.goto(self.base + query)
        self.settle()

    def settle(self) -> None:
        """Wait until no request, queued call or pending input of the page is under way."""
        self.tab.wait_for_selector('body[data-busy="0"]', state="attached", timeout=30_000)

    def text(self, selector: str) -> str:
        return self.tab.inner_text(selector).strip()

    def number(self, selector: str) -> float:
        return float(self.text(selector))

    def canvas(self, name: str) -> str:
        return self.tab.evaluate(f"document.getElementById('{name}').toDataURL()")

    def state(self) -> tuple[float, float]:
        data = self.tab.eval_on_selector("#value", "e => [e.dataset.x, e.dataset.y]")
        return float(data[0]), float(data[1])

    def query(self) -> dict[str, str]:
        return {k: v[0] for k, v in parse_qs(urlsplit(self.tab.url).query).items()}

    def set_field(self, name: str, text: str) -> None:
        self.tab.fill(f"#{name}", text)
        self.tab.press(f"#{name}", "Enter")
        self.settle()


@pytest.fixture()
def page(browser, server):
    tab = browser.new_page()
    p = Page(tab, server.url)
    yield p
    tab.close()
    outside = [u for u in p.requests if not u.startswith(server.url)]
    assert outside == [], f"requests outside the server: {outside}"
    assert p.errors == []


def shown_equals(text: str, exact: float) -> bool:
    """Whether the readout ``text`` is ``exact`` to the digits it shows."""
    mantissa = text.lower().split("e")[0].lstrip("+-")
    digits = len(mantissa.replace(".", "").lstrip("0")) or 1
    assert digits >= 6, text
    shown = float(text)
    ulp_of_text = 10.0 ** (math.floor(math.log10(abs(exact))) - digits + 1) if exact else 0.0
    return abs(shown - exact) <= 0.5 * ulp_of_text + 1e-15


def region_name(game: Game, x: float, y: float) -> str:
    return Region(int(game.region(x, y))).name.lower()


# ---------------------------------------------------------------------- a link restores a view
@pytest.mark.parametrize(
    ("query", "game", "x", "y"),
    [
        (PAPER_LINK, Game.paper(), 1.7, 0.3),
        ("?x=-2.5&y=1.2&rho_v=0.3&rho_l=4", Game.from_ratios(0.3, 4.0), -2.5, 1.2),
        ("?x=0.2&y=-1.1&evader_speed=2&pursuer_speed=0.5&half_axle=0.5&detection_radius=1.5",
         Game(2.0, 0.5, 0.5, 1.5), 0.2, -1.1),
        ("?x=1&y=0", Game.paper(), 1.0, 0.0),
    ],
)
def test_a_link_shows_the_librarys_value_and_region(page, query, game, x, y):
    page.open(query)
    assert shown_equals(page.text("#value"), float(game.value(x, y))), page.text("#value")
    assert page.text("#region") == region_name(game, x, y)
    assert page.state() == (x, y)
    assert float(page.tab.input_value("#state-x")) == x
    if "rho_v" in query:
        assert page.tab.is_checked("#mode-ratios")
        assert page.tab.is_visible("#rho_v") and not page.tab.is_visible("#pursuer_speed")


def test_the_default_view_is_the_section_vii_play(page, artifacts):
    page.open()
    x0, y0 = paper_initial_reduced()
    game = Game.paper()
    assert page.state() == pytest.approx((x0, y0), abs=1e-11)
    assert shown_equals(page.text("#value"), float(game.value(*page.state())))
    assert page.text("#region") == "dispersal"
    assert shown_equals(page.text("#escape-time"), float(game.value(*page.state())))
    page.tab.screenshot(path=str(artifacts / "section7.png"), full_page=True)
    assert (artifacts / "section7.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ---------------------------------------------------------------------- picking a state
def canvas_point(page: Page, fx: float, fy: float) -> tuple[float, float]:
    """Page coordinates of a point of the reduced canvas, as fractions of its size."""
    box = page.tab.locator("#reduced").bounding_box()
    return box["x"] + fx * box["width"], box["y"] + fy * box["height"]


def test_a_click_in_the_disk_sets_the_state(page):
    page.open(PAPER_LINK)
    before = page.text("#value")
    page.tab.mouse.click(*canvas_point(page, 0.72, 0.35))  # right of and above the centre
    page.settle()
    x, y = page.state()
    assert x > 0.5 and y > 0.2 and (x, y) != (1.7, 0.3)
    game = Game.paper()
    assert page.text("#value") != before
    assert shown_equals(page.text("#value"), float(game.value(x, y)))
    assert page.text("#region") == region_name(game, x, y)
    assert float(page.query()["x"]) == x
    assert float(page.query()["y"]) == y
    # the link of the new view restores it
    value = page.text("#value")
    other = Page(page.tab.context.new_page(), page.base)
    other.tab.goto(page.tab.url)
    other.settle()
    assert other.text("#value") == value and other.state() == (x, y)
    other.tab.close()


def test_a_drag_follows_the_pointer_and_plays_on_release(page):
    page.open(PAPER_LINK)
    page.tab.mouse.move(*canvas_point(page, 0.5, 0.3))
    page.tab.mouse.down()
    page.tab.mouse.move(*canvas_point(page, 0.35, 0.6), steps=8)
    page.tab.mouse.up()
    page.settle()
    x, y = page.state()
    assert x < 0 and y < 0
    assert shown_equals(page.text("#value"), float(Game.paper().value(x, y)))
    page.tab.wait_for_timeout(300)
    assert page.text("#play-pause") == "Pause" or page.number("#play-time") > 0


def test_hover_reads_v_and_the_region(page):
    page.open(PAPER_LINK)
    page.tab.mouse.move(*canvas_point(page, 0.8, 0.45))
    page.settle()
    line = page.text("#hover")
    m = re.match(r"\(x, y\) = \(([-\d.e]+), ([-\d.e]+)\) m: V = ([\d.e-]+) s, (\w+)", line)
    assert m, line
    x, y, v = (float(m.group(k)) for k in (1, 2, 3))
    assert v == pytest.approx(float(Game.paper().value(x, y)), abs=5e-3)
    assert m.group(4) in {"primary", "rotation", "transition", "dispersal"}
    page.tab.mouse.move(*canvas_point(page, 0.99, 0.02))  # a corner, outside the disk
    page.settle()
    assert "outside the detection region" in page.text("#hover")


# ---------------------------------------------------------------------- parameters
def test_an_invalid_parameter_is_shown_next_to_it_and_the_page_keeps_working(page, artifacts):
    page.open(PAPER_LINK)
    value = page.text("#value")
    page.set_field("pursuer_speed", "1.5")
    message = page.text("#error-pursuer_speed")
    assert "pursuer_speed must be < evader_speed" in message
    assert "invalid" in page.tab.get_attribute("#pursuer_speed", "class")
    assert "last valid game" in page.text("#param-error")
    assert page.text("#value") == value  # the last valid game stays
    page.tab.screenshot(path=str(artifacts / "invalid-parameter.png"), full_page=True)
    page.tab.mouse.click(*canvas_point(page, 0.3, 0.3))
    page.settle()
    x, y = page.state()
    assert shown_equals(page.text("#value"), float(Game.paper().value(x, y)))
    page.set_field("pursuer_speed", "abc")
    assert "pursuer_speed must be a number, got 'abc'" in page.text("#error-pursuer_speed")
    page.set_field("pursuer_speed", "0.3")
    assert page.text("#error-pursuer_speed") == "" and page.text("#param-error") == ""
    assert shown_equals(page.text("#value"), float(Game(1.0, 0.3, 1.0, 2.0).value(x, y)))
    assert page.query()["pursuer_speed"] == "0.3"


def test_a_broken_link_says_why_and_shows_the_default_game(page):
    page.open("?x=1&y=0.5&pursuer_speed=2")
    assert "pursuer_speed must be < evader_speed" in page.text("#error-pursuer_speed")
    assert "refused" in page.text("#param-error")
    assert shown_equals(page.text("#value"), float(Game.paper().value(1.0, 0.5)))
    page.open("?x=5&y=0")  # outside the disk
    assert "inside the detection region" in page.text("#error-state")
    assert page.text("#value") == "–"


def test_changing_rho_v_changes_the_partition(page):
    page.open("?x=1.2&y=0.8&rho_v=0.6&rho_l=2")
    image = page.canvas("reduced")
    page.set_field("rho_v", "0.2")
    assert page.canvas("reduced") != image
    assert "ρ_v = 0.2" in page.text("#derived")
    assert page.query()["rho_v"] == "0.2"
    assert shown_equals(page.text("#value"), float(Game.from_ratios(0.2, 2.0).value(1.2, 0.8)))
    # to the physical parameters: the same game, written out
    page.tab.check("#mode-physical")
    page.settle()
    assert float(page.tab.input_value("#pursuer_speed")) == pytest.approx(0.2)
    assert shown_equals(page.text("#value"), float(Game(1.0, 0.2, 1.0, 2.0).value(1.2, 0.8)))


def test_the_layers_can_be_switched_off(page, artifacts):
    page.open(PAPER_LINK)
    images = {page.canvas("reduced")}
    page.tab.uncheck("#show-regions")  # the heat map alone, in viridis
    images.add(page.canvas("reduced"))
    page.tab.locator("#reduced").screenshot(path=str(artifacts / "heatmap.png"))
    for layer in ("#show-heatmap", "#show-contours"):
        page.tab.uncheck(layer)
        images.add(page.canvas("reduced"))
    assert len(images) == 4


# ---------------------------------------------------------------------- plays
def test_a_chosen_strategy_shows_its_escape_time_next_to_v(page):
    # the server's play is limited in steps, not in time: the same answer under any load
    game = Game.paper()
    page.open("?x=1&y=-0.5")
    page.tab.select_option("#evader", "flee")
    page.settle()
    value = float(game.value(1.0, -0.5))
    xp, yp = reduced_to_realistic(1.0, -0.5, 0.0, 0.0, math.pi / 2)
    ref = simulate(game, (float(xp), float(yp), 0.0, 0.0, math.pi / 2), evader="flee",
                   max_time=play_horizon(game, value), max_steps=web_api.MAX_SERVER_STEPS)
    assert shown_equals(page.text("#escape-time"), ref.escape_time)
    assert shown_equals(page.text("#play-value"), value)
    difference = page.text("#difference")
    assert difference.startswith("+")
    assert float(difference) == pytest.approx(ref.escape_time - value, rel=1e-5)
    assert page.query()["evader"] == "flee"
    page.tab.select_option("#evader", "optimal")
    page.settle()
    assert page.text("#escape-time") == page.text("#play-value")
    assert "evader" not in page.query()


def test_a_play_too_long_to_show_says_so_and_v_is_still_shown(page):
    page.open("?x=0.6&y=0.4&rho_v=0.999999&rho_l=2")
    assert "the explorer plays at most" in page.text("#error-play")
    assert shown_equals(page.text("#value"), float(Game.from_ratios(0.999999, 2).value(0.6, 0.4)))
    assert page.text("#escape-time") == "–"
    assert page.tab.is_disabled("#play-pause")


def test_play_pause_and_the_time_slider(page):
    page.open(PAPER_LINK)
    duration = page.number("#play-duration")
    assert duration == pytest.approx(float(Game.paper().value(1.7, 0.3)), abs=1e-3)
    start = page.canvas("realistic")
    page.tab.click("#play-pause")
    assert page.text("#play-pause") == "Pause"
    page.tab.wait_for_timeout(500)
    page.tab.click("#play-pause")
    assert page.text("#play-pause") == "Play"
    paused = page.number("#play-time")
    assert 0 < paused < duration
    page.tab.wait_for_timeout(300)
    assert page.number("#play-time") == paused
    assert page.canvas("realistic") != start
    assert float(page.query()["t"]) == pytest.approx(paused, abs=1e-3)
    page.tab.focus("#time-slider")
    page.tab.keyboard.press("End")
    assert page.number("#play-time") == pytest.approx(duration, abs=1e-3)
    end = page.canvas("realistic")
    page.tab.keyboard.press("Home")
    assert page.number("#play-time") == 0
    assert page.canvas("realistic") == start != end
    # a link with t restores the paused time
    page.open(PAPER_LINK + "&t=1.25")
    assert page.number("#play-time") == pytest.approx(1.25, abs=1e-3)
    assert page.query()["t"] == "1.250"


def test_everything_comes_from_the_server(page):
    page.open(PAPER_LINK)
    page.tab.mouse.click(*canvas_point(page, 0.6, 0.6))
    page.settle()
    paths = {urlsplit(u).path for u in page.requests}
    assert {"/", "/static/app.js", "/static/explorer.css", "/api/config", "/api/partition",
            "/api/heatmap", "/api/solve", "/api/play"} <= paths
    assert all(u.startswith(page.base) for u in page.requests)


# ---------------------------------------------------------------------- phone, tablet, desktop
WIDTHS = {"phone": (390, 844), "tablet": (1024, 768), "desktop": (1440, 900)}

# Every control of the page, its box after scrolling it into view, and the viewport's size.
CONTROL_BOXES = """() => {
  const out = [];
  for (const el of document.querySelectorAll("main input, main select, main button")) {
    if (el.offsetParent === null) continue;  // a hidden field (the other parameter mode)
    el.scrollIntoView({ block: "center", inline: "nearest" });
    const r = el.getBoundingClientRect();
    out.push({ id: el.id || el.name || el.type, left: r.left, right: r.right, top: r.top,
               bottom: r.bottom, width: r.width });
  }
  window.scrollTo(0, 0);
  return { controls: out, width: innerWidth, height: innerHeight,
           scroll: document.documentElement.scrollWidth };
}"""

# The boxes of the colour bar's tick labels and title: of their text itself (a Range), not of
# their grid cells, so that a text running out of its cell would show.
COLORBAR_TEXT_BOXES = """() => Object.fromEntries(
  ["colorbar-min", "colorbar-label", "colorbar-max", "colorbar"].map((id) => {
    const el = document.getElementById(id);
    let r = el.getBoundingClientRect();
    if (id !== "colorbar") {
      const range = document.createRange();
      range.selectNodeContents(el);
      r = range.getBoundingClientRect();
    }
    return [id, { left: r.left, right: r.right, top: r.top, bottom: r.bottom }];
  }))"""


def _overlap(a: dict, b: dict) -> bool:
    return a["left"] < b["right"] and b["left"] < a["right"] and a["top"] < b["bottom"] \
        and b["top"] < a["bottom"]


@pytest.mark.parametrize("layout", list(WIDTHS))
def test_the_page_fits_phone_tablet_and_desktop_widths(page, artifacts, layout):
    width, height = WIDTHS[layout]
    page.tab.set_viewport_size({"width": width, "height": height})
    page.open(PAPER_LINK)
    page.tab.screenshot(path=str(artifacts / f"layout-{width}.png"), full_page=True)
    boxes = page.tab.evaluate(CONTROL_BOXES)
    # no sideways scrolling
    assert boxes["scroll"] <= boxes["width"] == width
    # every control (the four parameters, the state, the strategies, the player) whole on screen
    ids = {c["id"] for c in boxes["controls"]}
    assert {"evader_speed", "detection_radius", "state-x", "state-y", "evader", "pursuer",
            "play-pause", "time-slider", "speed", "show-contours"} <= ids
    for c in boxes["controls"]:
        assert c["width"] > 0, c
        assert 0 <= c["left"] and c["right"] <= width, c
        assert 0 <= c["top"] and c["bottom"] <= height, c
    # the colour bar: its 0, its title and its maximum apart, on the bar's width
    text = page.tab.evaluate(COLORBAR_TEXT_BOXES)
    bar = text.pop("colorbar")
    assert text["colorbar-max"]["right"] > text["colorbar-max"]["left"]  # not empty
    for a, b in [("colorbar-min", "colorbar-label"), ("colorbar-label", "colorbar-max"),
                 ("colorbar-min", "colorbar-max")]:
        assert not _overlap(text[a], text[b]), (a, b, text)
    for name, box in text.items():
        assert bar["left"] - 0.5 <= box["left"] and box["right"] <= bar["right"] + 0.5, (name, box)
    assert page.text("#colorbar-max") == f"{float(page.text('#colorbar-max').split()[0]):g} s"
    # the layout itself: one column on a phone, the panels side by side from a tablet on, and
    # the controls beside the panels on a desktop
    box = {name: page.tab.locator(f"#{name}").bounding_box()
           for name in ("controls", "reduced-panel", "realistic-panel")}
    reduced, realistic = box["reduced-panel"], box["realistic-panel"]
    if layout == "phone":
        assert realistic["y"] >= reduced["y"] + reduced["height"]
        assert reduced["y"] >= box["controls"]["y"] + box["controls"]["height"]
    else:
        assert realistic["y"] == pytest.approx(reduced["y"], abs=1)
        assert realistic["x"] >= reduced["x"] + reduced["width"]
        beside = box["controls"]["x"] + box["controls"]["width"] <= reduced["x"]
        assert beside == (layout == "desktop")


# ---------------------------------------------------------------------- contrast at r_d = 10
RD10 = "?x=3&y=-2&detection_radius=10"

# Pixels of the reduced canvas (RGB, 0-255) in a square of half-side `half` CSS px about (u, v).
PATCH = """([u, v, half]) => {
  const canvas = document.getElementById("reduced");
  const k = canvas.width / canvas.clientWidth;
  const ctx = canvas.getContext("2d");
  const s = Math.max(1, Math.round(2 * half * k));
  const d = ctx.getImageData(Math.round((u - half) * k), Math.round((v - half) * k), s, s).data;
  const out = [];
  for (let i = 0; i < d.length; i += 4) out.push([d[i], d[i + 1], d[i + 2]]);
  return out;
}"""


def reduced_px(page: Page, r: float, x: float, y: float) -> tuple[float, float]:
    """CSS pixel of the reduced canvas at (x, y) m: the page's view (reduced.js, view.js) shows
    [-1.1 r, 1.1 r]^2 with margins 44, 10, 10, 34 px (left, right, top, bottom), centred."""
    w, h = page.tab.evaluate("[document.getElementById('reduced').clientWidth, "
                             "document.getElementById('reduced').clientHeight]")
    k = min((w - 54) / (2.2 * r), (h - 44) / (2.2 * r))
    return 44 + (w - 54) / 2 + x * k, 10 + (h - 44) / 2 - y * k


def luminance(rgb) -> float:
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]


def test_at_a_large_detection_radius_the_regions_contours_and_golden_leg_keep_contrast(
        page, artifacts, server):
    import colorsys
    import json
    from urllib.request import urlopen

    page.open(RD10)
    page.tab.locator("#reduced-panel").screenshot(path=str(artifacts / "reduced-rd10.png"))
    game = Game(1.0, 0.6, 1.0, 10.0)
    golden = (0xda, 0xa5, 0x20)
    # the rotation region at its longest values (next to the centre) keeps the golden colour
    # of the paper's code: the same hue and at least 3/4 of its brightness
    x, y = 2.6, 0.9
    assert region_name(game, x, y) == "rotation"
    u, v = reduced_px(page, 10.0, x, y)
    with_contours = page.tab.evaluate(PATCH, [u, v, 6])
    page.tab.uncheck("#show-contours")
    page.settle()
    without = page.tab.evaluate(PATCH, [u, v, 6])
    background = sorted(without, key=luminance)[len(without) // 2]
    hue, _, val = colorsys.rgb_to_hsv(*(c / 255 for c in background))
    g_hue, _, g_val = colorsys.rgb_to_hsv(*(c / 255 for c in golden))
    assert abs(hue - g_hue) * 360 < 6 and val >= 0.75 * g_val, background
    # the contours there stand out of it: a contour pixel differs from the region by a quarter
    # of the luminance range at least
    contrast = max(abs(luminance(a) - luminance(b)) for a, b in
                   zip(with_contours, without, strict=True))
    assert contrast >= 64, contrast
    # the golden leg of the play (the rotation in place) is cased in dark: next to its golden
    # pixels lie pixels of at most half the luminance of both the leg and the region under it
    with urlopen(server.url + "api/play" + RD10) as answer:
        play = json.load(answer)
    legs = [k for k, rot in enumerate(play["rotating"][:-1]) if rot]
    assert legs
    k = legs[len(legs) // 2]
    (x0, y0), (x1, y1) = play["reduced"][k], play["reduced"][k + 1]
    assert region_name(game, (x0 + x1) / 2, (y0 + y1) / 2) == "rotation"
    u, v = reduced_px(page, 10.0, (x0 + x1) / 2, (y0 + y1) / 2)
    patch = page.tab.evaluate(PATCH, [u, v, 4])
    leg = [p for p in patch if abs(colorsys.rgb_to_hsv(*(c / 255 for c in p))[0] - g_hue) * 360 < 8
           and colorsys.rgb_to_hsv(*(c / 255 for c in p))[2] >= 0.75 * g_val]
    assert leg, patch
    darkest = min(luminance(p) for p in patch)
    assert darkest <= 0.5 * min(luminance(background), min(luminance(p) for p in leg)), darkest
