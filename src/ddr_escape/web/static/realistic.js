// ddr-escape explorer: the realistic-space panel. The world: the pursuer (the detection region's
// centre, blue) and the robot (red, with its wheels and heading), their paths, and the detection
// region at the current time of the animation.

import { sampleAt } from "./player.js";
import { View } from "./view.js";

export class RealisticPanel {
  constructor(canvas, colors) {
    this.view = new View(canvas);
    this.colors = colors;
    this.play = null;
    this.t = 0;
  }

  setPlay(play) {
    this.play = play;
    if (play) {
      const r = play.game.detection_radius;
      const b = play.game.half_axle;
      let x0 = Infinity; let x1 = -Infinity; let y0 = Infinity; let y1 = -Infinity;
      for (const s of play.states) {
        x0 = Math.min(x0, s[0] - r, s[2] - b); x1 = Math.max(x1, s[0] + r, s[2] + b);
        y0 = Math.min(y0, s[1] - r, s[3] - b); y1 = Math.max(y1, s[1] + r, s[3] + b);
      }
      const pad = 0.08 * Math.max(x1 - x0, y1 - y0);
      const cx = (x0 + x1) / 2;
      const cy = (y0 + y1) / 2;
      const half = Math.max(x1 - x0, y1 - y0) / 2 + pad;
      this.view.setBox(cx - half, cx + half, cy - half, cy + half);
    }
    this.draw();
  }

  setTime(t) {
    this.t = t;
    this.draw();
  }

  draw() {
    const v = this.view;
    const ctx = v.begin();
    const play = this.play;
    if (!play) return;
    const c = this.colors;
    const g = play.game;
    const b = g.half_axle;
    const st = play.states;
    ctx.save();
    v.clipToBox();
    // the detection region at the start (faint) and now
    const now = sampleAt(play, this.t);
    const [xp, yp, xe, ye, th] = now.state;
    v.circle(st[0][0], st[0][1], g.detection_radius);
    v.stroke("rgba(0,0,0,0.25)", 1, [4, 4]);
    v.circle(xp, yp, g.detection_radius);
    v.fill("rgba(31,119,180,0.07)");
    v.circle(xp, yp, g.detection_radius);
    v.stroke(c.circle, 1.5);
    // paths
    v.path(st.map((s) => s[0]), st.map((s) => s[1]));
    v.stroke(c.pursuer, 1.4);
    v.path(st.map((s) => s[2]), st.map((s) => s[3]));
    v.stroke(c.robot, 1.4);
    // the pursuer and its motion
    v.marker(xp, yp, "square", 10, c.pursuer, "#fff");
    const [, , speed, heading] = now.controls;
    if (speed > 0 && this.t < play.times[play.times.length - 1]) {
      v.arrow(xp, yp, heading, 0.6 * b, c.pursuer, 2);
    }
    // the robot: axle of length 2b, two wheels, the heading
    const ax = Math.cos(th - Math.PI / 2);
    const ay = Math.sin(th - Math.PI / 2); // to the robot's right
    const hx = Math.cos(th);
    const hy = Math.sin(th);
    v.path([xe - b * ax, xe + b * ax], [ye - b * ay, ye + b * ay]);
    v.stroke(c.robot, 2);
    for (const side of [-1, 1]) {
      const wx = xe + side * b * ax;
      const wy = ye + side * b * ay;
      v.path([wx - 0.3 * b * hx, wx + 0.3 * b * hx], [wy - 0.3 * b * hy, wy + 0.3 * b * hy]);
      v.stroke("#333", 5);
    }
    v.marker(xe, ye, "dot", 9, c.robot, "#fff");
    v.arrow(xe, ye, th, 0.8 * b, c.robot, 2);
    ctx.restore();
    v.axes();
  }
}
