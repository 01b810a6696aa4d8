// ddr-escape explorer: the page. Reads the state and the parameters from the URL, asks the
// server (every number is the library's), shows the readouts and keeps the URL in step, so
// that a link reproduces the view.

import { busy, decodeFloat32, getJSON, latest } from "./api.js";
import { Player, sampleAt } from "./player.js";
import { RealisticPanel } from "./realistic.js";
import { describe, drawColorbar as colorbar, playNote } from "./readouts.js";
import { ReducedPanel } from "./reduced.js";
import { fmt } from "./view.js";

const PHYSICAL = ["evader_speed", "pursuer_speed", "half_axle", "detection_radius"];
const RATIOS = ["rho_v", "rho_l"];
const HEAT_N = 240; // heat-map cells per side (a picture; the readouts are exact)
const $ = (id) => document.getElementById(id);

const app = {
  config: null,
  mode: "physical",
  game: null, // the query of the last valid game: {name: text}
  gameDict: null, // its four parameters, numbers
  xText: null,
  yText: null,
  play: null,
  playKey: null,
  autoplay: false,
  initialT: null,
};
let reduced;
let realistic;
let player;

// ---------------------------------------------------------------------- the URL
function writeURL() {
  const q = new URLSearchParams();
  if (app.xText !== null) { q.set("x", app.xText); q.set("y", app.yText); }
  for (const [k, v] of Object.entries(app.game || {})) q.set(k, v);
  if ($("evader").value !== "optimal") q.set("evader", $("evader").value);
  if ($("pursuer").value !== "optimal") q.set("pursuer", $("pursuer").value);
  if (!player.playing && player.t > 0) q.set("t", player.t.toFixed(3));
  history.replaceState(null, "", `/?${q}`);
}

function short(value) {
  return String(Number(Number(value).toPrecision(12)));
}

// ---------------------------------------------------------------------- the game
function gameQuery() {
  const names = app.mode === "ratios" ? RATIOS : PHYSICAL;
  return Object.fromEntries(names.map((name) => [name, $(name).value.trim()]));
}

function clearGameErrors() {
  for (const name of [...PHYSICAL, ...RATIOS]) {
    $(`error-${name}`).textContent = "";
    $(name).classList.remove("invalid");
  }
  $("param-error").textContent = "";
}

function showGameError(data) {
  const field = data.parameter && $(`error-${data.parameter}`);
  const visible = field && !field.closest(".field").classList.contains("hidden");
  if (visible) {
    field.textContent = data.error;
    $(data.parameter).classList.add("invalid");
  }
  const kept = app.gameDict
    ? ` Showing the last valid game (V_r = ${fmt(app.gameDict.evader_speed)} m/s, `
      + `V_d = ${fmt(app.gameDict.pursuer_speed)} m/s, b = ${fmt(app.gameDict.half_axle)} m, `
      + `r_d = ${fmt(app.gameDict.detection_radius)} m).`
    : "";
  $("param-error").textContent = (visible ? "Not applied." : `Not applied: ${data.error}.`) + kept;
}

function setMode(mode, fill = true) {
  app.mode = mode;
  $(`mode-${mode}`).checked = true;
  for (const el of document.querySelectorAll(".field")) {
    el.classList.toggle("hidden", el.dataset.mode !== mode);
  }
  if (fill && app.gameDict) {
    const g = app.gameDict;
    if (mode === "ratios") {
      $("rho_v").value = short(g.pursuer_speed / g.evader_speed);
      $("rho_l").value = short(g.detection_radius / g.half_axle);
    } else {
      for (const name of PHYSICAL) $(name).value = short(g[name]);
    }
  }
}

const applyGame = latest(async ({ query, keepErrors = false }) => {
  if (!keepErrors) clearGameErrors();
  const part = await getJSON("/api/partition", query);
  if (!part.ok) {
    showGameError(part.data);
    return;
  }
  app.game = query;
  app.gameDict = part.data.game;
  if (app.mode === "ratios") {
    for (const name of PHYSICAL) $(name).value = short(app.gameDict[name]);
  }
  $("derived").textContent = describe(part.data);
  reduced.setPartition(part.data);
  const heat = await getJSON("/api/heatmap", { ...query, n: HEAT_N });
  if (heat.ok) {
    reduced.setHeatmap(heat.data, decodeFloat32(heat.data.values));
    drawColorbar();
  }
  if (app.xText !== null) selectState(app.xText, app.yText, { force: true });
  writeURL();
});

// ---------------------------------------------------------------------- the state
function clearStateReadouts() {
  for (const id of ["value", "region", "terminal-angle", "phase-times", "evader-control",
    "pursuer-control"]) $(id).textContent = "–";
  delete $("value").dataset.x;
  delete $("value").dataset.y;
}

const solveState = latest(async ({ x, y }) => {
  const res = await getJSON("/api/solve", { x, y, ...app.game });
  if (!res.ok) {
    $("error-state").textContent = res.data.error;
    clearStateReadouts();
    return;
  }
  const s = res.data;
  $("error-state").textContent = "";
  $("value").textContent = s.value.toPrecision(12);
  $("value").dataset.x = String(s.x);
  $("value").dataset.y = String(s.y);
  $("region").textContent = s.region;
  $("terminal-angle").textContent = fmt(s.terminal_angle);
  $("phase-times").textContent = `${fmt(s.rotation_time)} + ${fmt(s.translation_time)}`;
  $("evader-control").textContent = `(${fmt(s.evader_control[0])}, ${fmt(s.evader_control[1])})`;
  $("pursuer-control").textContent = `${fmt(s.pursuer_control[0])} m/s, ${fmt(s.pursuer_control[1])} rad`;
});

function clearPlay(message) {
  $("error-play").textContent = message || "";
  $("play-note").textContent = "";
  for (const id of ["escape-time", "play-value", "difference"]) $(id).textContent = "–";
  app.play = null;
  reduced.setPlay(null, null);
  realistic.setPlay(null);
  player.load(0);
}

const playState = latest(async ({ x, y }) => {
  const evader = $("evader").value;
  const pursuer = $("pursuer").value;
  const query = { x, y, ...app.game, evader, pursuer };
  const key = JSON.stringify(query);
  const slow = setTimeout(() => { $("play-note").textContent = "computing the play…"; }, 250);
  const res = await getJSON("/api/play", query);
  clearTimeout(slow);
  if (!res.ok) {
    clearPlay(res.status === 400 && res.data.parameter === "x" ? "" : res.data.error);
    return;
  }
  let ghost = null;
  if (evader !== "optimal" || pursuer !== "optimal") {
    const opt = await getJSON("/api/play", { x, y, ...app.game });
    if (opt.ok) ghost = opt.data;
  }
  const play = res.data;
  app.play = play;
  app.playKey = key;
  $("error-play").textContent = "";
  $("play-note").textContent = playNote(play);
  $("escape-time").textContent = play.escape_time === null
    ? `no escape within ${fmt(play.max_time, 4)}` : play.escape_time.toPrecision(12);
  $("play-value").textContent = play.value.toPrecision(12);
  $("difference").textContent = play.difference === null ? "–"
    : (play.difference > 0 ? "+" : "") + fmt(play.difference, 6);
  reduced.setPlay(play, ghost);
  realistic.setPlay(play);
  const duration = play.times[play.times.length - 1];
  const t = app.initialT !== null ? app.initialT : 0;
  app.initialT = null;
  player.load(duration, t);
  writeURL();
  if (app.autoplay) {
    app.autoplay = false;
    player.play();
  }
});

function selectState(xText, yText, { force = false, autoplay = false } = {}) {
  const same = xText === app.xText && yText === app.yText;
  app.xText = xText;
  app.yText = yText;
  $("state-x").value = xText;
  $("state-y").value = yText;
  reduced.setSelected(Number(xText), Number(yText));
  if (autoplay) app.autoplay = true;
  if (same && !force) {
    if (app.autoplay && app.play && app.playKey === JSON.stringify({ x: xText, y: yText,
      ...app.game, evader: $("evader").value, pursuer: $("pursuer").value })) {
      app.autoplay = false;
      player.play();
    }
    return;
  }
  writeURL();
  solveState({ x: xText, y: yText });
  playState({ x: xText, y: yText });
}

// A clicked point, rounded to a tidy number of digits for the readouts and the URL.
function pick(x, y, final) {
  if (x === null) return;
  const r = app.gameDict.detection_radius;
  const digits = Math.max(0, 3 - Math.floor(Math.log10(r)));
  const xt = String(Number(x.toFixed(digits)));
  const yt = String(Number(y.toFixed(digits)));
  if (!(Math.hypot(Number(xt), Number(yt)) < r)) return;
  selectState(xt, yt, { autoplay: final });
}

const hover = latest(async (pt) => {
  const line = $("hover");
  if (pt === null) {
    line.textContent = "Hover over the disk to read V and the region.";
    return;
  }
  const where = `(x, y) = (${fmt(pt[0], 4)}, ${fmt(pt[1], 4)}) m`;
  if (pt[2] === "outside") {
    line.textContent = `${where}: outside the detection region (escaped, V = 0)`;
    return;
  }
  const res = await getJSON("/api/solve", { x: pt[0], y: pt[1], ...app.game });
  line.textContent = res.ok ? `${where}: V = ${fmt(res.data.value)} s, ${res.data.region}`
    : `${where}: ${res.data.error}`;
});

// ---------------------------------------------------------------------- animation readout
function showTime(t) {
  reduced.setTime(t);
  realistic.setTime(t);
  const play = app.play;
  if (!play) { $("now").textContent = "–"; return; }
  const s = sampleAt(play, t);
  const [u1, u2, vp, psi] = s.controls;
  const phase = play.rotating[s.k] ? "rotating in place" : "translating";
  $("now").textContent = `t = ${t.toFixed(3)} s: robot ${phase}, wheels (${fmt(u1, 4)}, `
    + `${fmt(u2, 4)}) m/s; pursuer ${fmt(vp, 4)} m/s at ${fmt(psi, 4)} rad (world)`;
}

function drawColorbar() {
  colorbar($("colorbar"), reduced.heat, {
    show: $("show-heatmap").checked, shade: $("show-regions").checked,
    step: reduced.levelStep, label: $("contour-step"), colors: app.config.colors,
    texts: { min: $("colorbar-min"), max: $("colorbar-max"), title: $("colorbar-label") },
  });
}

// ---------------------------------------------------------------------- start
function debounce(fn, ms) {
  let timer = null;
  return () => {
    if (timer === null) busy(1);
    else clearTimeout(timer);
    timer = setTimeout(() => { timer = null; busy(-1); fn(); }, ms);
  };
}

async function main() {
  const res = await getJSON("/api/config");
  if (!res.ok) {
    $("param-error").textContent = `The server did not answer: ${res.data.error}`;
    return;
  }
  const config = res.data;
  app.config = config;
  const root = document.documentElement.style;
  for (const name of ["primary", "rotation", "transition", "dispersal", "pursuer", "robot"]) {
    root.setProperty(`--${name}`, config.colors[name]);
  }
  const layers = { regions: $("show-regions"), heatmap: $("show-heatmap"), contours: $("show-contours") };
  reduced = new ReducedPanel($("reduced"), config.colors, config.widths, {
    onPick: pick, onHover: hover, layers,
  });
  realistic = new RealisticPanel($("realistic"), config.colors);
  player = new Player({
    button: $("play-pause"), slider: $("time-slider"), timeLabel: $("play-time"),
    durationLabel: $("play-duration"), speed: $("speed"), onTime: showTime,
  });
  $("play-pause").addEventListener("click", () => writeURL());
  $("time-slider").addEventListener("change", () => writeURL());
  for (const [id, names] of [["evader", config.evader_strategies], ["pursuer", config.pursuer_strategies]]) {
    for (const name of names) $(id).add(new Option(name, name));
  }

  // the URL's view, or the defaults (the Section VII game and initial state)
  const q = new URLSearchParams(location.search);
  const ratios = q.has("rho_v") || q.has("rho_l");
  for (const name of PHYSICAL) $(name).value = q.get(name) ?? short(config.game[name]);
  $("rho_v").value = q.get("rho_v") ?? short(config.game.pursuer_speed / config.game.evader_speed);
  $("rho_l").value = q.get("rho_l") ?? short(config.game.detection_radius / config.game.half_axle);
  setMode(ratios ? "ratios" : "physical", false);
  for (const id of ["evader", "pursuer"]) {
    const name = q.get(id);
    if (name !== null) {
      if ([...$(id).options].some((o) => o.value === name)) $(id).value = name;
      else $("error-play").textContent = `${id} must be one of ${[...$(id).options].map((o) => o.value).join(", ")}; got '${name}'`;
    }
  }
  app.xText = q.get("x") ?? short(config.state[0]);
  app.yText = q.get("y") ?? short(config.state[1]);
  if (q.has("t") && Number.isFinite(Number(q.get("t")))) app.initialT = Number(q.get("t"));

  // parameters: applied on Enter or leaving the field, and after a pause in typing
  const apply = () => applyGame({ query: gameQuery() });
  const applySoon = debounce(apply, 600);
  for (const name of [...PHYSICAL, ...RATIOS]) {
    $(name).addEventListener("change", apply);
    $(name).addEventListener("input", applySoon);
  }
  for (const mode of ["physical", "ratios"]) {
    $(`mode-${mode}`).addEventListener("change", () => { setMode(mode); apply(); });
  }
  for (const id of ["state-x", "state-y"]) {
    $(id).addEventListener("change", () => selectState($("state-x").value.trim(), $("state-y").value.trim()));
  }
  for (const id of ["evader", "pursuer"]) {
    $(id).addEventListener("change", () => {
      $("error-play").textContent = "";
      writeURL();
      playState({ x: app.xText, y: app.yText });
    });
  }
  for (const el of Object.values(layers)) {
    el.addEventListener("change", () => { reduced.draw(); drawColorbar(); });
  }
  window.addEventListener("resize", () => { reduced.draw(); realistic.draw(); drawColorbar(); });

  const first = gameQuery();
  const part = await getJSON("/api/partition", first);
  if (part.ok) {
    await applyGame({ query: first });
  } else {
    // a broken link: the message next to the control, and the default game meanwhile
    showGameError(part.data);
    const defaults = Object.fromEntries(PHYSICAL.map((name) => [name, short(config.game[name])]));
    await applyGame({ query: defaults, keepErrors: true });
    $("param-error").textContent = `The link's parameters were refused (${part.data.error}); `
      + "showing the default game until they are fixed.";
  }
  busy(-1);
}

main();
