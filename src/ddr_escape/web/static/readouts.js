// ddr-escape explorer: texts and the colour bar that explain what the panels show.

import { SHADE_MIN, SHADE_SPAN } from "./reduced.js";
import { fmt, viridis } from "./view.js";

// One line about the game: its ratios, the usable part, the regions' areas, V at the origin.
export function describe(p) {
  const arcs = p.usable_part.filter(([a, b]) => b > a).map(([a, b]) => `[${fmt(a, 4)}, ${fmt(b, 4)}]`);
  const rot = 100 * p.fractions.rotation;
  return `ρ_v = ${fmt(p.rho_v)}, ρ_l = ${fmt(p.rho_l)}. Usable part (bold): s in `
    + `${arcs.join(" ∪ ")} rad. Rotation region: ${rot.toFixed(1)} % of the disk. `
    + `V(0, 0) = ${fmt(p.value_at_origin)} s.`;
}

// How a play was computed.
export function playNote(play) {
  if (play.method === "exact") return "Optimal against optimal: the exact play (closed-form arcs).";
  const who = `${play.evader} against ${play.pursuer}`;
  const end = play.escape_time === null ? ` It has not escaped after ${fmt(play.max_time, 4)} s.` : "";
  if (play.method === "sampled") {
    return `${who}: continuous feedback chatters along a sliding mode here, so this play is `
      + `sample-and-hold with period ${fmt(play.control_period)} s (exact between samples).${end}`;
  }
  return `${who}: continuous feedback, integrated by the simulator (DOP853).${end}`;
}

// The heat map's colour scale, 0 to the largest V: grey shading over the regions, or viridis.
export function drawColorbar(canvas, heat, { show, shade, step, label }) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  canvas.width = Math.round(w * dpr);
  canvas.height = Math.round(h * dpr);
  const ctx = canvas.getContext("2d");
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  if (!heat || !show) return;
  const x0 = 44;
  const x1 = w - 10;
  for (let u = x0; u < x1; u++) {
    const t = (u - x0) / (x1 - x0);
    if (shade) {
      const g = Math.round(255 * (1 - (SHADE_MIN + SHADE_SPAN * t)));
      ctx.fillStyle = `rgb(${g},${g},${g})`;
    } else {
      const [r, gg, b] = viridis(t);
      ctx.fillStyle = `rgb(${r},${gg},${b})`;
    }
    ctx.fillRect(u, 2, 1, 12);
  }
  ctx.fillStyle = "#444";
  ctx.font = "11px system-ui, sans-serif";
  ctx.textBaseline = "top";
  ctx.textAlign = "left";
  ctx.fillText("0", x0, 17);
  ctx.textAlign = "right";
  ctx.fillText(`${fmt(heat.vmax, 4)} s`, x1, 17);
  ctx.textAlign = "center";
  ctx.fillText(`V, time to escape${shade ? " (darker: longer)" : ""}`, (x0 + x1) / 2, 17);
  ctx.textAlign = "right";
  ctx.fillText("V", x0 - 6, 2);
  label.textContent = step ? `contours of V every ${fmt(step)} s` : "contours of V";
}
