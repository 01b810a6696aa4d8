// ddr-escape explorer: a square canvas showing a box of the plane (x right, y up), in metres.
// Drawing helpers only; nothing here knows the game.

export class View {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.box = [-1, 1, -1, 1];
    this.margin = { left: 44, right: 10, top: 10, bottom: 34 };
    this.resize();
  }

  // Match the backing store to the element's size (sharp on high-DPI screens).
  resize() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(this.canvas.clientWidth || 400));
    const h = Math.max(1, Math.round(this.canvas.clientHeight || w));
    if (this.canvas.width !== Math.round(w * dpr) || this.canvas.height !== Math.round(h * dpr)) {
      this.canvas.width = Math.round(w * dpr);
      this.canvas.height = Math.round(h * dpr);
    }
    this.width = w;
    this.height = h;
    this.dpr = dpr;
  }

  // Show [x0, x1] x [y0, y1] with equal scales, centred in the plot area.
  setBox(x0, x1, y0, y1) {
    this.box = [x0, x1, y0, y1];
  }

  get scale() {
    const [x0, x1, y0, y1] = this.box;
    const m = this.margin;
    return Math.min((this.width - m.left - m.right) / (x1 - x0),
                    (this.height - m.top - m.bottom) / (y1 - y0));
  }

  px(x, y) {
    const [x0, x1, y0, y1] = this.box;
    const m = this.margin;
    const k = this.scale;
    const cx = m.left + (this.width - m.left - m.right) / 2;
    const cy = m.top + (this.height - m.top - m.bottom) / 2;
    return [cx + (x - (x0 + x1) / 2) * k, cy - (y - (y0 + y1) / 2) * k];
  }

  // Canvas CSS pixels back to the plane.
  world(px, py) {
    const [x0, x1, y0, y1] = this.box;
    const m = this.margin;
    const k = this.scale;
    const cx = m.left + (this.width - m.left - m.right) / 2;
    const cy = m.top + (this.height - m.top - m.bottom) / 2;
    return [(px - cx) / k + (x0 + x1) / 2, -(py - cy) / k + (y0 + y1) / 2];
  }

  begin() {
    this.resize();
    const ctx = this.ctx;
    ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    ctx.clearRect(0, 0, this.width, this.height);
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, this.width, this.height);
    return ctx;
  }

  path(xs, ys, close = false) {
    const ctx = this.ctx;
    ctx.beginPath();
    for (let i = 0; i < xs.length; i++) {
      const [u, v] = this.px(xs[i], ys[i]);
      if (i === 0) ctx.moveTo(u, v); else ctx.lineTo(u, v);
    }
    if (close) ctx.closePath();
  }

  circle(x, y, r) {
    const [u, v] = this.px(x, y);
    this.ctx.beginPath();
    this.ctx.arc(u, v, r * this.scale, 0, 2 * Math.PI);
  }

  // An arc of the circle of radius r about (x, y) over clockwise-from-+y angles [a, b], rad.
  arcClockwiseFromY(x, y, r, a, b) {
    const [u, v] = this.px(x, y);
    // canvas angles: from +x, clockwise on screen; a clockwise angle s from +y is s - pi/2
    this.ctx.beginPath();
    this.ctx.arc(u, v, r * this.scale, a - Math.PI / 2, b - Math.PI / 2);
  }

  stroke(color, width = 1, dash = null) {
    const ctx = this.ctx;
    ctx.strokeStyle = color;
    ctx.lineWidth = width;
    ctx.setLineDash(dash || []);
    ctx.stroke();
    ctx.setLineDash([]);
  }

  fill(color) {
    this.ctx.fillStyle = color;
    this.ctx.fill();
  }

  arrow(x, y, angle, length, color, width = 1.5) {
    const ctx = this.ctx;
    const [u0, v0] = this.px(x, y);
    const [u1, v1] = this.px(x + length * Math.cos(angle), y + length * Math.sin(angle));
    const head = Math.min(9, 0.45 * Math.hypot(u1 - u0, v1 - v0));
    const t = Math.atan2(v1 - v0, u1 - u0);
    ctx.beginPath();
    ctx.moveTo(u0, v0);
    ctx.lineTo(u1, v1);
    ctx.moveTo(u1 - head * Math.cos(t - 0.4), v1 - head * Math.sin(t - 0.4));
    ctx.lineTo(u1, v1);
    ctx.lineTo(u1 - head * Math.cos(t + 0.4), v1 - head * Math.sin(t + 0.4));
    this.stroke(color, width);
  }

  marker(x, y, shape, size, fill, stroke = "#000") {
    const ctx = this.ctx;
    const [u, v] = this.px(x, y);
    ctx.beginPath();
    if (shape === "square") ctx.rect(u - size / 2, v - size / 2, size, size);
    else if (shape === "cross") {
      ctx.moveTo(u - size / 2, v - size / 2); ctx.lineTo(u + size / 2, v + size / 2);
      ctx.moveTo(u + size / 2, v - size / 2); ctx.lineTo(u - size / 2, v + size / 2);
      this.stroke(stroke, 2);
      return;
    } else ctx.arc(u, v, size / 2, 0, 2 * Math.PI);
    if (fill) this.fill(fill);
    if (stroke) this.stroke(stroke, 1);
  }

  // A frame with ticks at round steps and axis labels.
  axes(xlabel = "x (m)", ylabel = "y (m)") {
    const ctx = this.ctx;
    const [x0, x1, y0, y1] = this.box;
    const [ul, vt] = this.px(x0, y1);
    const [ur, vb] = this.px(x1, y0);
    ctx.strokeStyle = "#9a9a9a";
    ctx.lineWidth = 1;
    ctx.strokeRect(ul, vt, ur - ul, vb - vt);
    ctx.fillStyle = "#444";
    ctx.font = "11px system-ui, sans-serif";
    const step = niceStep((x1 - x0) / 6);
    ctx.textAlign = "center";
    ctx.textBaseline = "top";
    for (let t = Math.ceil(x0 / step) * step; t <= x1 + 1e-9 * step; t += step) {
      const [u] = this.px(t, y0);
      ctx.beginPath(); ctx.moveTo(u, vb); ctx.lineTo(u, vb + 4); this.stroke("#777");
      ctx.fillText(formatTick(t, step), u, vb + 5);
    }
    ctx.textAlign = "right";
    ctx.textBaseline = "middle";
    for (let t = Math.ceil(y0 / step) * step; t <= y1 + 1e-9 * step; t += step) {
      const [, v] = this.px(x0, t);
      ctx.beginPath(); ctx.moveTo(ul, v); ctx.lineTo(ul - 4, v); this.stroke("#777");
      ctx.fillText(formatTick(t, step), ul - 6, v);
    }
    ctx.textAlign = "center";
    ctx.textBaseline = "bottom";
    ctx.fillText(xlabel, (ul + ur) / 2, this.height - 1);
    ctx.save();
    ctx.translate(11, (vt + vb) / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.textBaseline = "middle";
    ctx.fillText(ylabel, 0, 0);
    ctx.restore();
  }

  // Clip to the plot area (inside the frame).
  clipToBox() {
    const [x0, x1, y0, y1] = this.box;
    const [ul, vt] = this.px(x0, y1);
    const [ur, vb] = this.px(x1, y0);
    this.ctx.beginPath();
    this.ctx.rect(ul, vt, ur - ul, vb - vt);
    this.ctx.clip();
  }
}

export function niceStep(raw) {
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  const m = raw / p;
  return (m < 1.5 ? 1 : m < 3 ? 2 : m < 7 ? 5 : 10) * p;
}

function formatTick(t, step) {
  const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  const text = (Math.abs(t) < step * 1e-6 ? 0 : t).toFixed(Math.min(digits, 12));
  return text;
}

// Numbers for the readouts: `sig` significant digits, an exponent when very small or large.
export function fmt(value, sig = 6) {
  if (value === null || value === undefined || !Number.isFinite(value)) return "–";
  if (value === 0) return "0";
  const a = Math.abs(value);
  if (a < 1e-4 || a >= 1e7) return value.toExponential(Math.max(1, sig - 1));
  return String(Number(value.toPrecision(sig)));
}

// The viridis colour map, five stops, linearly interpolated: t in [0, 1] -> [r, g, b].
const VIRIDIS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
export function viridis(t) {
  const u = Math.min(1, Math.max(0, t)) * (VIRIDIS.length - 1);
  const i = Math.min(VIRIDIS.length - 2, Math.floor(u));
  const f = u - i;
  const a = VIRIDIS[i];
  const b = VIRIDIS[i + 1];
  return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])];
}
