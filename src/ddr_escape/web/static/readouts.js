// ddr-escape explorer: texts and the colour bar that explain what the panels show.

import { shadeAt } from "./reduced.js";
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

// The heat map's colour scale, 0 to the largest V, on the canvas; its tick labels and title are
// elements of the page (#colorbar-min, #colorbar-max, #colorbar-label), laid out by the style
// sheet in a grid so that they never overlap at any width. Over the regions: the shading over
// each region's colour (primary above, rotation below); the heat map alone: viridis.
export function drawColorbar(canvas, heat, { show, shade, step, label, colors, texts }) {
  const box = canvas.parentElement;
  box.hidden = !heat || !show;
  label.textContent = step ? `contours of V every ${fmt(step)} s` : "contours of V";
  if (box.hidden) return;
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth;
  const h = canvas.clientHeight;
  canvas.width = Math.round(w * dpr);
  canvas.height = Math.round(h * dpr);
  const ctx = canvas.getContext("2d");
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  const bands = shade ? [colors.primary, colors.rotation] : [null];
  const bh = h / bands.length;
  for (let u = 0; u < w; u++) {
    const t = w > 1 ? u / (w - 1) : 0;
    bands.forEach((base, i) => {
      if (base) {
        ctx.fillStyle = base;
        ctx.fillRect(u, i * bh, 1, bh);
        const [grey, alpha] = shadeAt(t);
        ctx.fillStyle = `rgba(${grey},${grey},${grey},${alpha})`;
      } else {
        const [r, g, b] = viridis(t);
        ctx.fillStyle = `rgb(${r},${g},${b})`;
      }
      ctx.fillRect(u, i * bh, 1, bh);
    });
  }
  ctx.strokeStyle = "rgba(0,0,0,0.3)";
  ctx.lineWidth = 1;
  ctx.strokeRect(0.5, 0.5, w - 1, h - 1);
  texts.min.textContent = "0";
  texts.max.textContent = `${fmt(heat.vmax, 4)} s`;
  texts.title.textContent = shade
    ? "V, time to escape: lighter is shorter, darker longer"
    : "V, time to escape (viridis)";
}
