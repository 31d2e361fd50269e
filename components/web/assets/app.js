// The Zenith web monitor's page: the event stream from /events into a drawing of the map,
// the robots and the components. No library: Canvas 2D, EventSource and fetch.
'use strict';

const palette = ['#d62728', '#1f77b4', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2',
  '#17becf', '#bcbd22', '#7f7f7f'];
const staleAfterMs = 3000;
const trailPoints = 600;

const state = {
  map: null,         // {map_id, version, landmarks: [...]}
  robots: new Map(), // ns -> {pose, trail: [[x, y]...], colour, receivedMs}
  components: [],
  selected: null,
  commandsAllowed: false,
  dirty: true,
};

// What the tests and a curious user can read: window.zenith.
const stats = {
  events: 0,
  snapshots: 0,
  poses: 0,
  connects: 0,
  drawn: 0,
  errors: 0,
  images: 0,
  // Per drawn pose: frame stamp -> drawn, and server event -> drawn (ms, last 1000).
  latencyFromStampMs: [],
  latencyFromServerMs: [],
};
window.zenith = {stats, state};
const pendingLatency = [];  // [stamp_ns, server_now_ns] of poses not drawn yet

function robotColour(ns) {
  const names = [...state.robots.keys()].sort();
  return palette[Math.max(0, names.indexOf(ns)) % palette.length];
}

function takeRobot(r, withTrail) {
  let kept = state.robots.get(r.ns);
  if (!kept) {
    kept = {trail: []};
    state.robots.set(r.ns, kept);
  }
  kept.pose = r;
  kept.receivedMs = Date.now();
  if (withTrail) {
    kept.trail = r.trail || [];
  } else {
    const last = kept.trail[kept.trail.length - 1];
    if (!last || Math.hypot(last[0] - r.x_m, last[1] - r.y_m) > 0.005) kept.trail.push([r.x_m, r.y_m]);
    if (kept.trail.length > trailPoints) kept.trail.splice(0, kept.trail.length - trailPoints);
  }
  if (state.selected === null) select(r.ns);
  if (r.ns === state.selected && r.image_stamp_ns > 0 && r.image_stamp_ns !== state.imageStamp)
    loadImage(r.ns, r.image_stamp_ns);
}

function onEvent(event) {
  stats.events++;
  switch (event.type) {
    case 'snapshot':
      stats.snapshots++;
      state.map = event.map;
      state.robots.clear();
      for (const r of event.robots) takeRobot(r, true);
      state.components = event.components;
      renderComponents();
      break;
    case 'poses':
      for (const r of event.robots) {
        takeRobot(r, false);
        stats.poses++;
        pendingLatency.push([r.stamp_ns, event.now_ns]);
      }
      break;
    case 'map':
      state.map = event.map;
      break;
    case 'components':
      state.components = event.components;
      renderComponents();
      break;
    case 'images':
      for (const i of event.images)
        if (i.ns === state.selected) loadImage(i.ns, i.stamp_ns);
      break;
  }
  state.dirty = true;
}

// --- Connection ----------------------------------------------------------------------
function setConnection(live, text) {
  const badge = document.getElementById('connection');
  badge.textContent = text;
  badge.className = 'badge ' + (live ? 'live' : 'down');
}

function onData(data) {
  try {
    onEvent(JSON.parse(data));
  } catch (e) {
    stats.errors++;
    console.warn('zenith: unreadable event: ' + e);
  }
}

function onOpen() {
  stats.connects++;
  setConnection(true, 'live');
}

// EventSource reconnects by itself (the server asks for a second between attempts).
function onLost() { setConnection(false, 'reconnecting'); }

async function loadSnapshot() {
  try {
    onEvent(await (await fetch('/api/state')).json());
  } catch (e) {
    setTimeout(loadSnapshot, 1000);
  }
}

// Through the tabs' shared stream (stream_worker.js) where the browser has shared workers,
// else a stream of this tab's own.
function connect() {
  if (window.SharedWorker) {
    const worker = new SharedWorker('/stream_worker.js');
    worker.port.onmessage = (m) => {
      const message = m.data;
      if (message.kind === 'data') onData(message.data);
      else if (message.kind === 'open') onOpen();
      else if (message.kind === 'error') onLost();
      else if (message.kind === 'joined') loadSnapshot();
    };
    worker.port.start();
    window.addEventListener('pagehide', () => worker.port.postMessage('close'));
    return;
  }
  const source = new EventSource('/events');
  source.onopen = onOpen;
  source.onmessage = (m) => onData(m.data);
  source.onerror = () => {
    onLost();
    if (source.readyState === EventSource.CLOSED) setTimeout(connect, 2000);
  };
}

async function loadHealth() {
  try {
    const health = await (await fetch('/api/health')).json();
    state.commandsAllowed = !!health.commands_allowed;
    renderComponents();
  } catch (e) {
    setTimeout(loadHealth, 1000);
  }
}

// --- Camera ---------------------------------------------------------------------------
// Overlays are named by their frame's stamp: a browser keeps images by URL, and a
// restarted server counts from the start again.
// One load at a time (the next announcement brings the newest); a load that has not
// ended after 3 s (its request lost as the server went away) is given up, so that it
// never holds back the overlays of a server that came back.
let imageLoading = null;
function loadImage(ns, stamp) {
  if (imageLoading && performance.now() - imageLoading.started < 3000) return;
  const loading = { started: performance.now() };
  imageLoading = loading;
  const img = document.getElementById('camera');
  const url = '/api/image?ns=' + encodeURIComponent(ns) + '&stamp=' + stamp;
  const next = new Image();
  next.onload = () => {
    if (imageLoading !== loading) return;  // given up: a newer one is on its way
    img.src = next.src;
    img.style.display = 'block';
    state.imageStamp = stamp;
    stats.images++;
    document.getElementById('camera-note').textContent = '';
    imageLoading = null;
  };
  next.onerror = () => {
    if (imageLoading === loading) imageLoading = null;
  };
  next.src = url;
}

function select(ns) {
  state.selected = ns;
  state.imageStamp = 0;
  document.getElementById('camera-robot').textContent = ns;
  document.getElementById('camera').style.display = 'none';
  const r = state.robots.get(ns);
  if (r && r.pose.image_stamp_ns > 0) loadImage(ns, r.pose.image_stamp_ns);
  state.dirty = true;
}

// --- Tables ---------------------------------------------------------------------------
function cell(row, text, className) {
  const td = row.insertCell();
  td.textContent = text;
  if (className) td.className = className;
  return td;
}

function fixed(x, digits) { return x === null || x === undefined ? '' : x.toFixed(digits); }

function renderRobots() {
  const body = document.querySelector('#robots tbody');
  body.replaceChildren();
  const now = Date.now();
  for (const ns of [...state.robots.keys()].sort()) {
    const r = state.robots.get(ns);
    const p = r.pose;
    const row = body.insertRow();
    row.dataset.ns = ns;
    if (ns === state.selected) row.classList.add('selected');
    if (now - r.receivedMs > staleAfterMs) row.classList.add('stale');
    row.onclick = () => select(ns);
    const name = cell(row, ns);
    name.style.borderLeft = '6px solid ' + robotColour(ns);
    cell(row, fixed(p.x_m, 3));
    cell(row, fixed(p.y_m, 3));
    cell(row, fixed(p.yaw_rad * 180 / Math.PI, 1));
    cell(row, fixed(p.rate_hz, 1));
    cell(row, p.error_m === null ? '' : fixed(p.error_m * 1000, 1));
    cell(row, String(p.map_version));
    cell(row, String(p.landmarks_used));
  }
}

async function sendCommand(c, transition) {
  const note = document.getElementById('command-result');
  note.textContent = c.node + ': ' + transition + '...';
  try {
    const response = await fetch('/api/lifecycle', {
      method: 'POST',
      headers: {'Content-Type': 'application/json'},
      body: JSON.stringify({ns: c.ns, component: c.component, transition}),
    });
    const answer = await response.json();
    note.textContent = c.node + ': ' + transition + ' ' +
        (answer.success ? 'done, now ' + answer.state
                        : 'refused: ' + (answer.message || answer.error || response.status));
  } catch (e) {
    note.textContent = c.node + ': ' + transition + ' failed: ' + e;
  }
}

function renderComponents() {
  const body = document.querySelector('#components tbody');
  body.replaceChildren();
  const levels = ['OK', 'WARN', 'ERROR', 'STALE'];
  for (const c of state.components) {
    const row = body.insertRow();
    row.dataset.node = c.node;
    row.dataset.state = c.values.state || '';
    cell(row, c.node);
    cell(row, c.container);
    cell(row, levels[c.level] || String(c.level), 'level-' + c.level);
    const status = cell(row, (c.values.state ? c.values.state + ': ' : '') + c.summary, 'summary');
    if (!state.commandsAllowed) continue;
    const actions = document.createElement('div');
    actions.className = 'actions';
    status.appendChild(actions);
    const transitions = {unconfigured: ['configure'], inactive: ['activate', 'cleanup'],
      active: ['deactivate']}[c.values.state] || [];
    for (const t of transitions) {
      const b = document.createElement('button');
      b.textContent = t;
      b.dataset.transition = t;
      b.onclick = () => sendCommand(c, t);
      actions.appendChild(b);
    }
  }
}

// --- Map ------------------------------------------------------------------------------
// The view (map frame -> canvas) changes only when the map changes or a robot leaves it;
// the grid and the landmarks are painted once per view into a background layer, and each
// frame draws that layer and the robots.
const background = document.createElement('canvas');
let view = null;  // {x0, y0, x1, y1, scale, margin, mapVersion}

function setText(id, text) {
  const e = document.getElementById(id);
  if (e.textContent !== text) e.textContent = text;
}

function fitView(canvas) {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  const grow = (x, y) => {
    x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
  };
  if (state.map) for (const l of state.map.landmarks) grow(l.x_m, l.y_m);
  for (const r of state.robots.values()) {
    grow(r.pose.x_m, r.pose.y_m);
    for (const t of r.trail) grow(t[0], t[1]);
  }
  if (!isFinite(x0)) [x0, y0, x1, y1] = [0, 0, 1, 1];
  [x0, y0, x1, y1] = [x0 - 0.5, y0 - 0.5, x1 + 0.5, y1 + 0.5];
  const margin = 30;
  const scale = Math.min((canvas.width - 2 * margin) / (x1 - x0), (canvas.height - 2 * margin) / (y1 - y0));
  view = {x0, y0, x1, y1, scale, margin, height: canvas.height, map: state.map};
  paintBackground(canvas);
}

function U(x) { return view.margin + (x - view.x0) * view.scale; }
function V(y) { return view.height - view.margin - (y - view.y0) * view.scale; }
function inView(x, y) { return x >= view.x0 && x <= view.x1 && y >= view.y0 && y <= view.y1; }

// Scale factors that make uncertainties of millimetres visible: the smallest power of ten
// bringing the median to a few pixels. Shown in the legend.
function exaggeration(sigmas, metresPerPixel) {
  const finite = sigmas.filter((s) => s > 0 && isFinite(s)).sort((a, b) => a - b);
  if (!finite.length) return 1;
  const median = finite[Math.floor(finite.length / 2)];
  let k = 1;
  while (median * k < 4 * metresPerPixel && k < 1e6) k *= 10;
  return k;
}

function paintBackground(canvas) {
  background.width = canvas.width;
  background.height = canvas.height;
  const ctx = background.getContext('2d', {alpha: false});
  const {x0, y0, x1, y1} = view;
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  // A metre grid.
  ctx.strokeStyle = '#eee';
  ctx.lineWidth = 1;
  ctx.fillStyle = '#999';
  ctx.font = '10px sans-serif';
  for (let gx = Math.ceil(x0); gx <= x1; gx++) {
    ctx.beginPath(); ctx.moveTo(U(gx), V(y0)); ctx.lineTo(U(gx), V(y1)); ctx.stroke();
    ctx.fillText(String(gx), U(gx) + 2, canvas.height - 4);
  }
  for (let gy = Math.ceil(y0); gy <= y1; gy++) {
    ctx.beginPath(); ctx.moveTo(U(x0), V(gy)); ctx.lineTo(U(x1), V(gy)); ctx.stroke();
    ctx.fillText(String(gy), 2, V(gy) - 2);
  }
  if (!state.map) return;
  const k = exaggeration(state.map.landmarks.map((l) => l.std_xy_m), 1 / view.scale);
  setText('landmark-scale', String(k));
  for (const l of state.map.landmarks) {
    ctx.fillStyle = '#555';
    ctx.fillRect(U(l.x_m) - 4, V(l.y_m) - 4, 8, 8);
    ctx.fillStyle = '#333';
    ctx.fillText(String(l.id), U(l.x_m) + 6, V(l.y_m) - 6);
    if (l.std_xy_m > 0) {
      ctx.strokeStyle = 'rgba(80, 80, 80, 0.5)';
      ctx.beginPath();
      ctx.arc(U(l.x_m), V(l.y_m), 3 * l.std_xy_m * k * view.scale, 0, 2 * Math.PI);
      ctx.stroke();
    }
  }
  setText('map-info', 'map \'' + (state.map.map_id || '') + '\' version ' + state.map.version +
          ', ' + state.map.landmarks.length + ' landmarks');
}

function draw() {
  const canvas = document.getElementById('map');
  const ctx = canvas.getContext('2d', {alpha: false});
  const robots = [...state.robots.entries()];
  if (!view || view.map !== state.map || robots.some(([, r]) => !inView(r.pose.x_m, r.pose.y_m)))
    fitView(canvas);
  ctx.drawImage(background, 0, 0);
  // Robots: trail, covariance ellipse, body.
  const sigmas = robots.map(([, r]) => Math.sqrt(Math.max(r.pose.cov_xy[0], r.pose.cov_xy[2])));
  const k = exaggeration(sigmas, 1 / view.scale);
  setText('ellipse-scale', String(k));
  const now = Date.now();
  ctx.font = '10px sans-serif';
  for (const [ns, r] of robots) {
    const colour = robotColour(ns);
    const p = r.pose;
    ctx.globalAlpha = now - r.receivedMs > staleAfterMs ? 0.3 : 1;
    if (r.trail.length > 1) {
      ctx.strokeStyle = colour;
      ctx.globalAlpha *= 0.35;
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.moveTo(U(r.trail[0][0]), V(r.trail[0][1]));
      for (const t of r.trail) ctx.lineTo(U(t[0]), V(t[1]));
      ctx.stroke();
      ctx.globalAlpha /= 0.35;
    }
    // The 2-sigma ellipse of the position covariance [a b; b c].
    const [a, b, c] = p.cov_xy;
    if (a > 0 && c > 0) {
      const mean = (a + c) / 2, spread = Math.sqrt(((a - c) / 2) ** 2 + b * b);
      const major = Math.sqrt(mean + spread), minor = Math.sqrt(Math.max(0, mean - spread));
      const angle = 0.5 * Math.atan2(2 * b, a - c);
      ctx.strokeStyle = colour;
      ctx.setLineDash([4, 3]);
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.ellipse(U(p.x_m), V(p.y_m), Math.max(1, 2 * major * k * view.scale),
                  Math.max(1, 2 * minor * k * view.scale), -angle, 0, 2 * Math.PI);
      ctx.stroke();
      ctx.setLineDash([]);
    }
    // The body: a triangle along the heading (y up on the map, down on the canvas).
    const u = U(p.x_m), v = V(p.y_m), h = -p.yaw_rad;
    const at = (d, t) => [u + d * Math.cos(h + t), v + d * Math.sin(h + t)];
    ctx.fillStyle = colour;
    ctx.beginPath();
    ctx.moveTo(...at(14, 0));
    ctx.lineTo(...at(9, 2.4));
    ctx.lineTo(...at(9, -2.4));
    ctx.closePath();
    ctx.fill();
    ctx.fillStyle = '#222';
    ctx.fillText(ns, u + 12, v + 14);
    ctx.globalAlpha = 1;
  }
  stats.drawn++;
  const drawnNs = Date.now() * 1e6;
  for (const [stamp, server] of pendingLatency.splice(0)) {
    stats.latencyFromStampMs.push((drawnNs - stamp) / 1e6);
    stats.latencyFromServerMs.push((drawnNs - server) / 1e6);
  }
  for (const list of [stats.latencyFromStampMs, stats.latencyFromServerMs])
    if (list.length > 1000) list.splice(0, list.length - 1000);
}

// The map at the display's rate; the robots' table (DOM, dearer) four times a second.
let tableDirty = true;
function frame() {
  if (state.dirty) {
    state.dirty = false;
    tableDirty = true;
    draw();
  }
  requestAnimationFrame(frame);
}
setInterval(() => {
  if (!tableDirty) return;
  tableDirty = false;
  renderRobots();
}, 250);

// Stale robots grey out even when nothing arrives.
setInterval(() => { state.dirty = true; }, 1000);
loadHealth();
connect();
requestAnimationFrame(frame);
