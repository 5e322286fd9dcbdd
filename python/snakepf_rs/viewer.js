// The player of snakepf's HTML viewer (snakepf_rs/viewer.py), run once by Bokeh when the page's
// document is ready. In scope (the CustomJS arguments):
// - `runs`: per run, the frame times `t`, centre of mass `cx`, `cy`, link offsets from it
//   `offsets` [frame][link][xy], link angles `angles` [frame][link], `n`, `half_length`;
// - `sources`: per run, the `body`, `ends`, `head`, `trace` and `whole_trace` data sources;
// - `cursors` (a time span per plot), `plots` (the plot of each series, by name), `duration`;
// - the widgets `slider`, `play_button`, `previous`, `next_button`, `speed`, `follow_toggle`,
//   `clock` and `choose` (the series shown);
// - `scene` and `whole` (the fixed view, [x0, x1, y0, y1]).
// It sets `window.snakepf` (see viewer.py's docstring).

// The last frame of `run` at or before `time` (the first before the run starts).
function frameAt(run, time) {
  const t = run.t;
  let low = 0;
  let high = t.length - 1;
  if (time >= t[high]) return high;
  while (low < high) {
    const middle = (low + high + 1) >> 1;
    if (t[middle] <= time + 1e-9) low = middle;
    else high = middle - 1;
  }
  return low;
}

// The drawn links of `run` at frame `k`: centres and angles, tail first.
function linksOf(run, k) {
  const links = [];
  for (let i = 0; i < run.n; i++) {
    const o = 2 * (k * run.n + i);
    links.push({x: run.cx[k] + run.offsets[o], y: run.cy[k] + run.offsets[o + 1], angle: run.angles[k * run.n + i]});
  }
  return links;
}

const state = {time: 0, playing: false, speed: 1, follow: follow_toggle.active, frames: runs.map(() => 0)};
let syncing = false;

function draw(number, k) {
  const run = runs[number];
  const source = sources[number];
  const links = linksOf(run, k);
  const l = run.half_length;
  const x = links.map((link) => link.x);
  const y = links.map((link) => link.y);
  const angle = links.map((link) => link.angle);
  // Capsule ends: the tail's tip, then each link's front end (the last is the head's tip).
  const ex = [x[0] - l * Math.cos(angle[0])];
  const ey = [y[0] - l * Math.sin(angle[0])];
  for (let i = 0; i < run.n; i++) {
    ex.push(x[i] + l * Math.cos(angle[i]));
    ey.push(y[i] + l * Math.sin(angle[i]));
  }
  source.body.data = {x: x, y: y, angle: angle};
  source.ends.data = {x: ex, y: ey};
  source.head.data = {x: [ex[run.n]], y: [ey[run.n]]};
  // Plain views of the frames so far (no copy).
  source.trace.data = {x: new Float64Array(run.cx.buffer, run.cx.byteOffset, k + 1), y: new Float64Array(run.cy.buffer, run.cy.byteOffset, k + 1)};
}

function centre(x, y) {
  const halfWidth = (scene.x_range.end - scene.x_range.start) / 2;
  const halfHeight = (scene.y_range.end - scene.y_range.start) / 2;
  scene.x_range.setv({start: x - halfWidth, end: x + halfWidth});
  scene.y_range.setv({start: y - halfHeight, end: y + halfHeight});
}

function show(time) {
  state.time = Math.min(Math.max(time, 0), duration);
  for (let number = 0; number < runs.length; number++) {
    const k = frameAt(runs[number], state.time);
    state.frames[number] = k;
    draw(number, k);
  }
  for (const cursor of cursors) cursor.location = state.time;
  if (state.follow) {
    const k = state.frames[0];
    centre(runs[0].cx[k], runs[0].cy[k]);
  }
  clock.text = "t = " + state.time.toFixed(2) + " s";
  syncing = true;
  slider.value = state.time;
  syncing = false;
}

let lastTick = null;
function tick(now) {
  if (!state.playing) return;
  if (lastTick !== null) {
    const next = state.time + ((now - lastTick) / 1000) * state.speed;
    show(next);
    if (next >= duration) {
      pause();
      return;
    }
  }
  lastTick = now;
  window.requestAnimationFrame(tick);
}

function play() {
  if (state.playing) return;
  if (state.time >= duration) runs.forEach((run, number) => {
  sources[number].whole_trace.data = {x: run.cx, y: run.cy};
});
show(0);
  state.playing = true;
  lastTick = null;
  play_button.label = "❚❚ pause";
  window.requestAnimationFrame(tick);
}

function pause() {
  state.playing = false;
  play_button.label = "▶ play";
}

// One frame of the first run back or forth.
function stepFrame(by) {
  const run = runs[0];
  const k = Math.min(Math.max(frameAt(run, state.time) + by, 0), run.t.length - 1);
  pause();
  show(run.t[k]);
}

play_button.on_event("button_click", () => (state.playing ? pause() : play()));
previous.on_event("button_click", () => stepFrame(-1));
next_button.on_event("button_click", () => stepFrame(1));
slider.connect(slider.properties.value.change, () => {
  if (!syncing) show(slider.value);
});
speed.connect(speed.properties.value.change, () => {
  state.speed = Number(speed.value);
});
follow_toggle.connect(follow_toggle.properties.active.change, () => {
  state.follow = follow_toggle.active;
  if (!state.follow) {
    scene.x_range.setv({start: whole[0], end: whole[1]});
    scene.y_range.setv({start: whole[2], end: whole[3]});
  }
  show(state.time);
});
choose.connect(choose.properties.value.change, () => {
  const shown = new Set(choose.value);
  for (const [name, plot] of Object.entries(plots)) plot.visible = shown.has(name);
});

window.snakepf = {
  get time() {
    return state.time;
  },
  set time(value) {
    show(Number(value));
  },
  get duration() {
    return duration;
  },
  get playing() {
    return state.playing;
  },
  get speed() {
    return state.speed;
  },
  set speed(value) {
    state.speed = Number(value);
  },
  get follow() {
    return state.follow;
  },
  set follow(value) {
    follow_toggle.active = Boolean(value);
  },
  get runs() {
    return runs.length;
  },
  play: play,
  pause: pause,
  links: (number = 0) => linksOf(runs[number], state.frames[number]),
};
runs.forEach((run, number) => {
  sources[number].whole_trace.data = {x: run.cx, y: run.cy};
});
show(0);
