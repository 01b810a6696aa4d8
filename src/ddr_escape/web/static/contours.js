// ddr-escape explorer: contour lines of the value grid, for the picture (marching squares).
// The grid comes from the server (/api/heatmap); this only traces its level sets.

import { niceStep } from "./view.js";

// Round levels between lo and hi, about `count` of them: {step, levels}.
export function niceLevels(lo, hi, count = 8) {
  if (!(hi > lo)) return { step: 0, levels: [] };
  const step = niceStep((hi - lo) / count);
  const levels = [];
  for (let v = Math.ceil(lo / step) * step; v < hi; v += step) {
    if (v > lo) levels.push(v);
  }
  return { step, levels };
}

// Segments of the level set {V = level} on an n x n grid (row-major, row 0 at the top).
// Returns a flat array [i0, j0, i1, j1, ...] in fractional (row, column) grid indices.
// Cells with a NaN corner (outside the disk) are skipped.
export function contourSegments(values, n, level) {
  const out = [];
  const at = (i, j) => values[i * n + j];
  const cross = (a, b) => (level - a) / (b - a);
  for (let i = 0; i < n - 1; i++) {
    for (let j = 0; j < n - 1; j++) {
      const a = at(i, j);         // top left
      const b = at(i, j + 1);     // top right
      const c = at(i + 1, j + 1); // bottom right
      const d = at(i + 1, j);     // bottom left
      if (Number.isNaN(a) || Number.isNaN(b) || Number.isNaN(c) || Number.isNaN(d)) continue;
      const code = (a > level ? 8 : 0) | (b > level ? 4 : 0) | (c > level ? 2 : 0) | (d > level ? 1 : 0);
      if (code === 0 || code === 15) continue;
      const top = [i, j + cross(a, b)];
      const right = [i + cross(b, c), j + 1];
      const bottom = [i + 1, j + cross(d, c)];
      const left = [i + cross(a, d), j];
      const seg = (p, q) => out.push(p[0], p[1], q[0], q[1]);
      switch (code) {
        case 1: case 14: seg(left, bottom); break;
        case 2: case 13: seg(bottom, right); break;
        case 3: case 12: seg(left, right); break;
        case 4: case 11: seg(top, right); break;
        case 6: case 9: seg(top, bottom); break;
        case 7: case 8: seg(left, top); break;
        case 5: case 10: {
          // a saddle: decide by the cell's mean
          const centre = (a + b + c + d) / 4;
          if ((centre > level) === (code === 5)) { seg(left, top); seg(bottom, right); }
          else { seg(left, bottom); seg(top, right); }
          break;
        }
        default: break;
      }
    }
  }
  return out;
}
