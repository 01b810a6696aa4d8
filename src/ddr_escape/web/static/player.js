// ddr-escape explorer: the animation of a play (play, pause, time slider, speed) and sampling a
// play at any time between the server's samples.

const TICKS = 1000; // slider resolution

function wrapPi(a) {
  return a - 2 * Math.PI * Math.round(a / (2 * Math.PI));
}

// The play at time t (s): realistic state [xp, yp, xe, ye, theta], reduced [x, y], the controls
// in force and the index k of the sample at or before t. Linear between samples (the server
// sends 400 of them plus every switch and the escape instant).
export function sampleAt(play, t) {
  const times = play.times;
  const last = times.length - 1;
  if (last <= 0 || t <= times[0]) {
    return { k: 0, state: play.states[0], reduced: play.reduced[0], controls: play.controls[0] };
  }
  if (t >= times[last]) {
    return { k: last, state: play.states[last], reduced: play.reduced[last], controls: play.controls[last] };
  }
  let lo = 0;
  let hi = last;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid; else hi = mid;
  }
  const f = (t - times[lo]) / (times[hi] - times[lo] || 1);
  const a = play.states[lo];
  const b = play.states[hi];
  const state = a.map((v, i) => (i === 4 ? v + f * wrapPi(b[4] - a[4]) : v + f * (b[i] - v)));
  const ra = play.reduced[lo];
  const rb = play.reduced[hi];
  const reduced = [ra[0] + f * (rb[0] - ra[0]), ra[1] + f * (rb[1] - ra[1])];
  return { k: lo, state, reduced, controls: play.controls[lo] };
}

export class Player {
  constructor({ button, slider, timeLabel, durationLabel, speed, onTime }) {
    this.button = button;
    this.slider = slider;
    this.timeLabel = timeLabel;
    this.durationLabel = durationLabel;
    this.speed = speed;
    this.onTime = onTime;
    this.duration = 0;
    this.t = 0;
    this.playing = false;
    this.lastFrame = null;
    this.slider.max = String(TICKS);
    button.addEventListener("click", () => (this.playing ? this.pause() : this.play()));
    slider.addEventListener("input", () => {
      this.pause();
      this.seek((Number(slider.value) / TICKS) * this.duration);
    });
    this.frame = this.frame.bind(this);
  }

  // A new play of `duration` seconds; keeps t if asked (clamped), else starts at 0.
  load(duration, t = 0) {
    this.duration = Math.max(0, duration || 0);
    this.durationLabel.textContent = this.duration.toFixed(3);
    this.button.disabled = !(this.duration > 0);
    this.slider.disabled = !(this.duration > 0);
    this.seek(Math.min(Math.max(0, t), this.duration));
  }

  seek(t) {
    this.t = t;
    this.slider.value = String(this.duration > 0 ? Math.round((t / this.duration) * TICKS) : 0);
    this.timeLabel.textContent = t.toFixed(3);
    this.onTime(t);
  }

  play() {
    if (!(this.duration > 0)) return;
    if (this.t >= this.duration) this.seek(0);
    this.playing = true;
    this.button.textContent = "Pause";
    this.lastFrame = null;
    requestAnimationFrame(this.frame);
  }

  pause() {
    this.playing = false;
    this.button.textContent = "Play";
  }

  frame(now) {
    if (!this.playing) return;
    if (this.lastFrame !== null) {
      const dt = ((now - this.lastFrame) / 1000) * Number(this.speed.value || 1);
      const t = Math.min(this.duration, this.t + dt);
      this.seek(t);
      if (t >= this.duration) {
        this.pause();
        return;
      }
    }
    this.lastFrame = now;
    requestAnimationFrame(this.frame);
  }
}
