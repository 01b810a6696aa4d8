// ddr-escape explorer: the reduced-space panel. The partition in the paper's colour code, the
// value as a heat map with contours, the usable part, the selected state and the play.
// Click or drag sets the state; hovering reports the cursor's position.

import { contourSegments, niceLevels } from "./contours.js";
import { sampleAt } from "./player.js";
import { View, viridis } from "./view.js";

// The heat map over the region colours: white at V = 0 fading out at V = max/2, then black
// fading in to V = max. At most LIGHTEN (white) and DARKEN (black) of opacity, so that each
// region keeps its colour of the paper's code at every value and whatever the game (at r_d = 10
// the longest values cover the whole centre of the disk, which a darkening alone turned brown).
export const LIGHTEN = 0.4;
export const DARKEN = 0.22;

// The overlay for a value t = V / max V in [0, 1]: [grey level 0 or 255, opacity in [0, 1]].
export function shadeAt(t) {
  const u = Math.min(1, Math.max(0, t));
  return u < 0.5 ? [255, LIGHTEN * (1 - 2 * u)] : [0, DARKEN * (2 * u - 1)];
}

export class ReducedPanel {
  constructor(canvas, colors, widths, { onPick, onHover, layers }) {
    this.view = new View(canvas);
    this.colors = colors;
    this.widths = widths;
    this.layers = layers; // {regions, heatmap, contours}: checkboxes
    this.partition = null;
    this.heat = null;
    this.heatImage = null;
    this.play = null;
    this.ghost = null;
    this.selected = null;
    this.t = 0;
    this.onPick = onPick;
    this.onHover = onHover;
    this.dragging = false;
    canvas.addEventListener("pointerdown", (e) => this.pointer(e, "down"));
    canvas.addEventListener("pointermove", (e) => this.pointer(e, "move"));
    canvas.addEventListener("pointerup", (e) => this.pointer(e, "up"));
    canvas.addEventListener("pointercancel", () => { this.dragging = false; });
    canvas.addEventListener("pointerleave", () => this.onHover(null));
  }

  get radius() {
    return this.partition ? this.partition.game.detection_radius : 1;
  }

  pointer(event, kind) {
    const rect = this.view.canvas.getBoundingClientRect();
    const [x, y] = this.view.world(event.clientX - rect.left, event.clientY - rect.top);
    const inside = Math.hypot(x, y) < this.radius;
    if (kind === "down" && inside && event.button === 0) {
      this.dragging = true;
      this.view.canvas.setPointerCapture(event.pointerId);
      this.onPick(x, y, false);
    } else if (kind === "move") {
      if (this.dragging && inside) this.onPick(x, y, false);
      this.onHover(inside ? [x, y] : [x, y, "outside"]);
    } else if (kind === "up" && this.dragging) {
      this.dragging = false;
      if (inside) this.onPick(x, y, true);
      else this.onPick(null, null, true);
    }
  }

  setPartition(partition) {
    this.partition = partition;
    const r = partition.game.detection_radius;
    this.view.setBox(-1.1 * r, 1.1 * r, -1.1 * r, 1.1 * r);
    this.draw();
  }

  setHeatmap(heat, values) {
    this.heat = heat;
    this.heatValues = values;
    const { levels, step } = niceLevels(0, heat.vmax || 0, 9);
    this.levels = levels;
    this.levelStep = step;
    this.contours = levels.map((level) => contourSegments(values, heat.n, level));
    this.heatImage = null; // rebuilt for the current layers
    this.draw();
  }

  setPlay(play, ghost) {
    this.play = play;
    this.ghost = ghost;
    this.draw();
  }

  setSelected(x, y) {
    this.selected = Number.isFinite(x) && Number.isFinite(y) ? [x, y] : null;
    this.draw();
  }

  setTime(t) {
    this.t = t;
    this.draw();
  }

  // The heat map as an n x n image: viridis alone, or a darkening over the region colours.
  buildHeatImage(shade) {
    const { n, vmax } = this.heat;
    const image = document.createElement("canvas");
    image.width = n;
    image.height = n;
    const ctx = image.getContext("2d");
    const data = ctx.createImageData(n, n);
    const values = this.heatValues;
    for (let k = 0; k < n * n; k++) {
      const v = values[k];
      if (Number.isNaN(v)) continue; // transparent outside the disk
      const t = vmax > 0 ? v / vmax : 0;
      if (shade) {
        const [grey, alpha] = shadeAt(t);
        data.data[4 * k] = grey;
        data.data[4 * k + 1] = grey;
        data.data[4 * k + 2] = grey;
        data.data[4 * k + 3] = Math.round(255 * alpha);
      } else {
        const [r, g, b] = viridis(t);
        data.data[4 * k] = r;
        data.data[4 * k + 1] = g;
        data.data[4 * k + 2] = b;
        data.data[4 * k + 3] = 255;
      }
    }
    ctx.putImageData(data, 0, 0);
    return image;
  }

  draw() {
    const v = this.view;
    const ctx = v.begin();
    if (!this.partition) return;
    const c = this.colors;
    const p = this.partition;
    const r = p.game.detection_radius;
    const b = p.game.half_axle;
    const show = {
      regions: this.layers.regions.checked,
      heatmap: this.layers.heatmap.checked,
      contours: this.layers.contours.checked,
    };
    ctx.save();
    v.circle(0, 0, r);
    ctx.clip();
    if (show.regions) {
      for (const poly of p.polygons.primary) { v.path(poly.x, poly.y, true); v.fill(c.primary); }
      for (const poly of p.polygons.rotation) { v.path(poly.x, poly.y, true); v.fill(c.rotation); }
    }
    if (this.heat && show.heatmap) {
      const shade = show.regions;
      if (!this.heatImage || this.heatImage.shade !== shade) {
        this.heatImage = this.buildHeatImage(shade);
        this.heatImage.shade = shade;
      }
      const [u0, v0] = v.px(-r, r);
      const [u1, v1] = v.px(r, -r);
      ctx.imageSmoothingEnabled = true;
      ctx.drawImage(this.heatImage, u0, v0, u1 - u0, v1 - v0);
    }
    if (this.heat && show.contours) {
      const n = this.heat.n;
      const h = (2 * r) / n;
      ctx.beginPath();
      for (const segs of this.contours) {
        for (let k = 0; k < segs.length; k += 4) {
          // grid (row i, column j) -> cell centre x = -r + (j + 0.5) h, y = r - (i + 0.5) h
          const [a0, b0] = v.px(-r + (segs[k + 1] + 0.5) * h, r - (segs[k] + 0.5) * h);
          const [a1, b1] = v.px(-r + (segs[k + 3] + 0.5) * h, r - (segs[k + 2] + 0.5) * h);
          ctx.moveTo(a0, b0);
          ctx.lineTo(a1, b1);
        }
      }
      if (show.heatmap && !show.regions) {
        v.stroke("rgba(255,255,255,0.7)", 0.8);
      } else {
        // a light casing under a dark line: visible over the light and the dark end of the shading
        v.stroke("rgba(255,255,255,0.5)", 2.6);
        v.stroke("rgba(0,0,0,0.72)", 1);
      }
    }
    ctx.restore();
    // the singular surfaces
    for (const seg of p.dispersal) {
      v.path([seg[0][0], seg[1][0]], [seg[0][1], seg[1][1]]);
      v.stroke(c.dispersal, this.widths.surface);
    }
    for (const curve of p.transition) {
      v.path(curve.x, curve.y);
      v.stroke(c.transition, this.widths.surface);
    }
    // the detection circle, bold on the usable part, and the robot's radius b (dashed)
    v.circle(0, 0, r);
    v.stroke(c.circle, this.widths.circle);
    for (const [lo, hi] of p.usable_part) {
      if (hi > lo) {
        v.arcClockwiseFromY(0, 0, r, lo, hi);
        ctx.lineCap = "butt";
        v.stroke(c.circle, this.widths.usable);
      }
    }
    v.circle(0, 0, b);
    v.stroke(c.evader, 1.3, [6, 4]);
    // the robot at the origin, heading +y
    ctx.beginPath();
    const [ox, oy] = v.px(0, 0);
    ctx.moveTo(ox, oy - 9); ctx.lineTo(ox - 6, oy + 6); ctx.lineTo(ox + 6, oy + 6); ctx.closePath();
    v.fill(c.robot);
    this.drawPlay();
    v.axes();
  }

  drawPlay() {
    const v = this.view;
    const c = this.colors;
    if (this.ghost) {
      const xs = this.ghost.reduced.map((q) => q[0]);
      const ys = this.ghost.reduced.map((q) => q[1]);
      v.path(xs, ys);
      v.stroke("rgba(30,30,30,0.75)", 1.5, [4, 3]);
    }
    const play = this.play;
    if (play && play.reduced.length > 1) {
      const pts = play.reduced;
      const ctx = v.ctx;
      ctx.save();
      ctx.lineCap = "round";
      ctx.lineJoin = "round";
      // a white halo and a dark casing, then the path: golden where the robot rotates in place,
      // blue elsewhere (the casing keeps the golden leg apart from the golden region under it)
      v.path(pts.map((q) => q[0]), pts.map((q) => q[1]));
      v.stroke("rgba(255,255,255,0.95)", 6.5);
      v.stroke("rgba(17,17,17,0.9)", 4.3);
      for (let k = 0; k < pts.length - 1; k++) {
        v.path([pts[k][0], pts[k + 1][0]], [pts[k][1], pts[k + 1][1]]);
        v.stroke(play.rotating[k] ? c.rotation : c.primary_line, 2.5);
      }
      ctx.restore();
      const last = pts[pts.length - 1];
      if (play.escaped) v.marker(last[0], last[1], "cross", 10, null, "#000");
      const now = sampleAt(play, this.t);
      v.marker(now.reduced[0], now.reduced[1], "square", 10, c.pursuer, "#fff");
    }
    if (this.selected) {
      v.marker(this.selected[0], this.selected[1], "dot", 9, "#000", "#fff");
    }
  }
}
