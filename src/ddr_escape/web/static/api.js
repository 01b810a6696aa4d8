// ddr-escape explorer: calls to the server's JSON API, and running the latest of a stream of calls.

// GET path?params; resolves to {ok, status, data}. data is the JSON body: the result, or
// {error, parameter, status} for a refused request. A network failure is {ok: false, status: 0}.
export async function getJSON(path, params = {}) {
  const query = new URLSearchParams();
  for (const [key, value] of Object.entries(params)) {
    if (value !== undefined && value !== null) query.set(key, String(value));
  }
  const url = query.toString() ? `${path}?${query}` : path;
  try {
    const response = await fetch(url, { cache: "no-store" });
    let data = null;
    try {
      data = await response.json();
    } catch {
      data = { error: `the server answered ${response.status} without JSON`, parameter: null };
    }
    return { ok: response.ok, status: response.status, data };
  } catch (err) {
    return { ok: false, status: 0, data: { error: `no answer from the server (${err})`, parameter: null } };
  }
}

// How many tasks are under way (requests, queued calls, a pending debounce), shown as the
// body's data-busy attribute: "0" when the page has settled (tests wait for it).
let activity = 1; // the page's start-up, ended by app.js
export function busy(delta) {
  activity += delta;
  document.body.dataset.busy = String(activity);
}

// Wrap an async task so that at most one runs at a time and only the latest argument waits:
// while the mouse is dragged, each answer is for a recent state, never a queue of old ones.
export function latest(task) {
  let running = false;
  let pending = null;
  let waiters = [];
  async function loop() {
    running = true;
    while (pending !== null) {
      const arg = pending.arg;
      pending = null;
      try {
        await task(arg);
      } catch (err) {
        console.error(err);
      }
    }
    running = false;
    busy(-1);
    const done = waiters;
    waiters = [];
    done.forEach((resolve) => resolve());
  }
  return function (arg) {
    pending = { arg };
    const finished = new Promise((resolve) => waiters.push(resolve));
    if (!running) {
      busy(1);
      loop();
    }
    return finished;
  };
}

// Decode the heat map's base64 float32 little-endian values.
export function decodeFloat32(base64) {
  const bytes = Uint8Array.from(atob(base64), (ch) => ch.charCodeAt(0));
  const view = new DataView(bytes.buffer);
  const out = new Float32Array(bytes.length / 4);
  for (let k = 0; k < out.length; k++) out[k] = view.getFloat32(4 * k, true);
  return out;
}
