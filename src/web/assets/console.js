// mbemud web console: one WebSocket of updates (status, latest ping, track point), drawn on
// canvases; controls posted to /api/control with the token of the URL (docs/web.md).
'use strict';

const token = new URLSearchParams(location.search).get('token') || '';
const state = { status: null, ping: null, chart: null, chartImage: null, track: [],
                schema: [], wfDepth: [0, 1], authorised: false };
const $ = (id) => document.getElementById(id);
const CLASS_COLOURS = ['#2f80ed', '#27ae60', '#f2994a', '#9aa5b1'];

// Pages
for (const b of document.querySelectorAll('#tabs button')) {
  b.addEventListener('click', () => {
    for (const o of document.querySelectorAll('#tabs button')) o.classList.toggle('active', o === b);
    for (const p of document.querySelectorAll('.page'))
      p.classList.toggle('active', p.id === 'page-' + b.dataset.page);
    history.replaceState(null, '', location.search + '#' + b.dataset.page);
    redraw();
  });
}
// #chart (etc.) in the URL opens that page.
{
  const b = document.querySelector(`#tabs button[data-page="${location.hash.slice(1)}"]`);
  if (b) setTimeout(() => b.click(), 0);
}

function fitCanvas(c) {
  const r = window.devicePixelRatio || 1;
  const w = Math.max(100, Math.round(c.clientWidth * r));
  const h = Math.round(Number(c.getAttribute('height')) * r);
  if (c.width !== w || c.height !== h) { c.width = w; c.height = h; c.style.height = (h / r) + 'px'; }
  return r;
}

// Swath: depth against across-track distance, the true seabed under it.
function drawSwath() {
  const c = $('swath'), p = state.ping;
  const r = fitCanvas(c), g = c.getContext('2d');
  g.clearRect(0, 0, c.width, c.height);
  if (!p || p.across_m.length === 0) { message(g, c, 'waiting for a ping'); return; }
  const xs = p.across_m, zs = p.depth_m, ts = p.true_depth_m;
  let xmax = 1, zmin = Infinity, zmax = -Infinity;
  for (let i = 0; i < xs.length; i++) {
    if (p.class[i] !== 3) { xmax = Math.max(xmax, Math.abs(xs[i])); zmin = Math.min(zmin, zs[i]); zmax = Math.max(zmax, zs[i]); }
    if (ts[i] !== null) { zmin = Math.min(zmin, ts[i]); zmax = Math.max(zmax, ts[i]); }
  }
  if (!isFinite(zmin)) { zmin = 0; zmax = 1; }
  const pad = Math.max(1, (zmax - zmin) * 0.15);
  zmin = Math.max(0, zmin - pad); zmax += pad; xmax *= 1.05;
  const L = 58 * r, R = 16 * r, T = 14 * r, B = 34 * r, W = c.width - L - R, H = c.height - T - B;
  const X = (x) => L + (x + xmax) / (2 * xmax) * W, Y = (z) => T + (z - zmin) / (zmax - zmin) * H;
  axes(g, r, L, T, W, H, -xmax, xmax, zmin, zmax, 'across-track (m, starboard +)', 'depth (m)');
  // True seabed
  g.strokeStyle = '#8b5a2b'; g.lineWidth = 2 * r; g.beginPath();
  let pen = false;
  for (let i = 0; i < xs.length; i++) {
    if (ts[i] === null || p.class[i] === 3) { pen = false; continue; }
    if (pen) g.lineTo(X(xs[i]), Y(ts[i])); else g.moveTo(X(xs[i]), Y(ts[i]));
    pen = true;
  }
  g.stroke();
  // Soundings
  const byQ = $('by-quality').checked;
  let qmax = 1e-6;
  for (const q of p.quality) qmax = Math.max(qmax, q);
  for (let i = 0; i < xs.length; i++) {
    if (p.class[i] === 3) continue;
    g.fillStyle = byQ ? qualityColour(p.quality[i] / qmax) : CLASS_COLOURS[p.class[i]];
    g.beginPath(); g.arc(X(xs[i]), Y(zs[i]), 2.4 * r, 0, 2 * Math.PI); g.fill();
  }
  $('swath-info').textContent = `ping ${p.ping_counter} · ${xs.length} beams · heading ${p.heading_deg.toFixed(1)}°`;
}

function qualityColour(t) {  // good (low) green to poor (high) red
  const a = Math.min(1, Math.max(0, t));
  return `rgb(${Math.round(40 + 200 * a)},${Math.round(170 - 110 * a)},${Math.round(90 - 40 * a)})`;
}

function axes(g, r, L, T, W, H, x0, x1, y0, y1, xl, yl) {
  g.strokeStyle = '#d9e2ec'; g.fillStyle = '#616e7c'; g.lineWidth = r;
  g.font = `${11 * r}px system-ui, sans-serif`;
  const ticks = (a, b) => { const s = niceStep((b - a) / 6); const out = []; for (let v = Math.ceil(a / s) * s; v <= b; v += s) out.push(v); return out; };
  g.textAlign = 'center';
  for (const v of ticks(x0, x1)) {
    const x = L + (v - x0) / (x1 - x0) * W;
    g.beginPath(); g.moveTo(x, T); g.lineTo(x, T + H); g.stroke();
    g.fillText(fmt(v), x, T + H + 14 * r);
  }
  g.textAlign = 'right';
  for (const v of ticks(y0, y1)) {
    const y = T + (v - y0) / (y1 - y0) * H;
    g.beginPath(); g.moveTo(L, y); g.lineTo(L + W, y); g.stroke();
    g.fillText(fmt(v), L - 6 * r, y + 4 * r);
  }
  g.textAlign = 'center'; g.fillText(xl, L + W / 2, T + H + 29 * r);
  g.save(); g.translate(14 * r, T + H / 2); g.rotate(-Math.PI / 2); g.fillText(yl, 0, 0); g.restore();
}
function niceStep(s) { const p = Math.pow(10, Math.floor(Math.log10(s))); const m = s / p; return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p; }
function fmt(v) { return Math.abs(v) >= 100 || Number.isInteger(v) ? v.toFixed(0) : v.toFixed(1); }
function message(g, c, text) {
  g.fillStyle = '#9aa5b1'; g.font = `${14 * (window.devicePixelRatio || 1)}px system-ui`;
  g.textAlign = 'center'; g.fillText(text, c.width / 2, c.height / 2);
}

// Waterfall: one column per ping update, depth-coloured, newest on the right.
const wf = document.createElement('canvas');
wf.width = 600; wf.height = 256;
function depthColour(t) {
  const stops = [[255, 240, 120], [60, 200, 120], [20, 140, 200], [40, 40, 140]];
  const x = Math.min(0.999, Math.max(0, t)) * (stops.length - 1), i = Math.floor(x), f = x - i;
  return stops[i].map((v, k) => Math.round(v + (stops[i + 1][k] - v) * f));
}
function addWaterfall(p) {
  const g = wf.getContext('2d');
  g.drawImage(wf, -1, 0);
  const img = g.createImageData(1, wf.height);
  let zmin = Infinity, zmax = -Infinity;
  for (let i = 0; i < p.depth_m.length; i++) if (p.class[i] !== 3) { zmin = Math.min(zmin, p.depth_m[i]); zmax = Math.max(zmax, p.depth_m[i]); }
  if (isFinite(zmin)) {
    // Colour scale follows the data slowly so that the picture stays comparable.
    const [a, b] = state.wfDepth;
    state.wfDepth = a === 0 && b === 1 ? [zmin, zmax] : [Math.min(zmin, a * 0.98 + zmin * 0.02), Math.max(zmax, b * 0.98 + zmax * 0.02)];
  }
  const [d0, d1] = state.wfDepth, n = p.depth_m.length;
  for (let y = 0; y < wf.height; y++) {
    const i = Math.floor(y / wf.height * n), k = y * 4;
    if (n === 0 || p.class[i] === 3) { img.data[k + 3] = 0; continue; }
    const c = depthColour((p.depth_m[i] - d0) / Math.max(1e-3, d1 - d0));
    img.data[k] = c[0]; img.data[k + 1] = c[1]; img.data[k + 2] = c[2]; img.data[k + 3] = 255;
  }
  g.putImageData(img, wf.width - 1, 0);
  $('wf-range').textContent = `port at top · depth ${d0.toFixed(1)}–${d1.toFixed(1)} m (yellow shallow, blue deep)`;
}
function drawWaterfall() {
  const c = $('waterfall'); fitCanvas(c);
  const g = c.getContext('2d');
  g.imageSmoothingEnabled = false;
  g.clearRect(0, 0, c.width, c.height);
  g.drawImage(wf, 0, 0, c.width, c.height);
}

// Chart: hillshade, coverage, track, ship.
const cov = { canvas: document.createElement('canvas') };
function chartTransform(c) {
  const k = state.chart;
  const sx = c.width / (k.east_max_m - k.east_min_m), sy = c.height / (k.north_max_m - k.north_min_m);
  const s = Math.min(sx, sy), ox = (c.width - s * (k.east_max_m - k.east_min_m)) / 2, oy = (c.height - s * (k.north_max_m - k.north_min_m)) / 2;
  return { s, ox, oy, x: (e) => ox + (e - k.east_min_m) * s, y: (n) => oy + (k.north_max_m - n) * s };
}
function paintCoverage(a, b) {
  if (!state.chart || a.length < 6 || b.length < 6) return;
  const c = cov.canvas, g = c.getContext('2d'), t = chartTransform(c);
  g.fillStyle = 'rgba(255, 196, 0, 0.45)';
  g.beginPath();
  g.moveTo(t.x(a[3]), t.y(a[2])); g.lineTo(t.x(a[5]), t.y(a[4]));
  g.lineTo(t.x(b[5]), t.y(b[4])); g.lineTo(t.x(b[3]), t.y(b[2])); g.closePath(); g.fill();
}
function drawChart() {
  const c = $('chart'), r = fitCanvas(c), g = c.getContext('2d');
  g.clearRect(0, 0, c.width, c.height);
  if (!state.chart || !state.chart.available) { message(g, c, 'no terrain'); return; }
  if (cov.canvas.width !== c.width || cov.canvas.height !== c.height) {
    cov.canvas.width = c.width; cov.canvas.height = c.height;
    for (let i = 1; i < state.track.length; i++) paintCoverage(state.track[i - 1], state.track[i]);
  }
  const t = chartTransform(c), k = state.chart;
  if (state.chartImage) g.drawImage(state.chartImage, t.x(k.east_min_m), t.y(k.north_max_m),
                                    (k.east_max_m - k.east_min_m) * t.s, (k.north_max_m - k.north_min_m) * t.s);
  g.drawImage(cov.canvas, 0, 0);
  g.strokeStyle = '#d62828'; g.lineWidth = 1.5 * r; g.beginPath();
  state.track.forEach((p, i) => (i ? g.lineTo(t.x(p[1]), t.y(p[0])) : g.moveTo(t.x(p[1]), t.y(p[0]))));
  g.stroke();
  const p = state.ping;
  if (p && p.north_m !== undefined) {
    const x = t.x(p.east_m), y = t.y(p.north_m), h = p.heading_deg * Math.PI / 180;
    g.save(); g.translate(x, y); g.rotate(h);
    g.fillStyle = '#fff'; g.strokeStyle = '#102a43'; g.lineWidth = 1.5 * r;
    g.beginPath(); g.moveTo(0, -11 * r); g.lineTo(6 * r, 8 * r); g.lineTo(-6 * r, 8 * r); g.closePath(); g.fill(); g.stroke();
    g.restore();
  }
  $('chart-info').textContent = `depth ${k.depth_min_m}–${k.depth_max_m} m · ${state.track.length} track points · north up`;
}

// Status
function rows(id, pairs) {
  $(id).innerHTML = pairs.map(([k, v]) => `<tr><td>${esc(k)}</td><td>${esc(String(v))}</td></tr>`).join('');
}
function esc(s) { return s.replace(/[&<>"]/g, (ch) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[ch])); }
function showStatus(s) {
  state.status = s;
  $('state').textContent = s.pinging ? 'pinging' : 'stopped';
  $('state').className = 'pill ' + (s.pinging ? 'on' : 'off');
  $('pings').textContent = s.pings;
  $('rate').textContent = (s.ping_rate_hz || 0).toFixed(1);
  $('depth').textContent = s.last_depth_m !== undefined ? s.last_depth_m.toFixed(1) : '–';
  $('fault').classList.toggle('hidden', !s.fault_active);
  if (!s.counters) return;
  rows('st-sonar', [['pinging', s.pinging], ['pings', s.pings], ['ping rate (Hz)', s.ping_rate_hz],
    ['missed pings', s.missed_pings], ['overruns', s.overruns], ['ping worker CPU', (100 * s.worker_cpu_share).toFixed(1) + ' %'],
    ['navigation age (s)', s.nav_seen ? s.nav_age_s : 'none'], ['navigation stale', s.nav_stale],
    ['nadir depth (m)', s.last_depth_m], ['fault active', s.fault_active]]);
  rows('st-clock', [['source', s.clock.source], ['set', s.clock.set], ['offset (s)', s.clock.offset_s.toFixed(6)],
    ['1PPS configured', s.clock.pps_configured], ['1PPS edges', s.clock.pps_edges], ['1PPS used', s.clock.pps_used]]);
  $('st-inputs').innerHTML = '<tr><th>input</th><th>accepted</th><th>rejected</th><th>by reason</th><th>state</th></tr>' +
    s.inputs.map((i) => `<tr><td>${esc(i.name)}</td><td>${i.accepted}</td><td>${i.rejected}</td><td>${esc(Object.entries(i.rejected_by_reason).map(([k, v]) => k + ' ' + v).join(', ') || '–')}</td><td>${i.connected ? 'open' : 'disconnected'}</td></tr>`).join('');
  $('st-outputs').innerHTML = '<tr><th>output</th><th>sent</th><th>dropped</th><th>clients</th><th>detail</th></tr>' +
    s.outputs.map((o) => `<tr><td>${esc(o.name)}</td><td>${o.sent}</td><td>${o.dropped}</td><td>${o.clients}</td><td>${esc(o.detail || '')}</td></tr>`).join('');
  rows('st-web', [['browsers', s.web.clients], ['frames sent', s.web.frames_sent], ['frames dropped (slow browsers)', s.web.frames_dropped],
    ['controls applied', s.web.controls_applied], ['refused: host', s.web.refused.bad_host], ['refused: origin', s.web.refused.bad_origin],
    ['refused: no token', s.web.refused.no_token]]);
  rows('st-counters', Object.entries(s.counters));
  syncControls(s.controls);
}

// Controls
const PING_KEYS = ['max_rate_hz', 'fixed_interval_s', 'max_angle_port_deg', 'max_angle_stbd_deg', 'recording'];
const LABELS = { max_rate_hz: 'maximum ping rate (Hz, 0 = model)', fixed_interval_s: 'fixed interval (s, 0 = physics)',
  max_angle_port_deg: 'port swath limit (°, 0 = preset)', max_angle_stbd_deg: 'starboard swath limit (°, 0 = preset)',
  recording: 'recording', nav_dropout: 'navigation dropout', svp_bias_m_s: 'wrong SVP: bias (m/s)',
  roll_bias_deg: 'attitude bias: roll (°)', pitch_bias_deg: 'attitude bias: pitch (°)', datagram_loss_percent: 'datagram loss (%)' };
function buildForms() {
  for (const [id, pick] of [['form-ping', (k) => PING_KEYS.includes(k)], ['form-faults', (k) => !PING_KEYS.includes(k) && k !== 'pinging']]) {
    const f = $(id);
    f.innerHTML = '';
    for (const s of state.schema.filter((x) => pick(x.key))) {
      const l = document.createElement('label'); l.textContent = LABELS[s.key] || s.key; l.htmlFor = 'c-' + s.key;
      const i = document.createElement('input'); i.id = 'c-' + s.key; i.dataset.key = s.key;
      if (s.kind === 'flag') i.type = 'checkbox'; else { i.type = 'number'; i.min = s.min; i.max = s.max; i.step = 'any'; }
      i.disabled = !state.authorised;
      i.addEventListener('change', () => post({ [s.key]: s.kind === 'flag' ? i.checked : Number(i.value) }));
      f.append(l, i);
    }
  }
}
function syncControls(c) {
  if (!c) return;
  for (const i of document.querySelectorAll('form input')) {
    if (document.activeElement === i) continue;
    const v = c[i.dataset.key];
    if (i.type === 'checkbox') i.checked = !!v; else i.value = v;
  }
}
async function post(body, path = '/api/control', type = 'application/json') {
  const msg = path === '/api/svp' ? $('svp-msg') : $('control-msg');
  try {
    const r = await fetch(path, { method: 'POST', headers: { 'Content-Type': type, Authorization: 'Bearer ' + token },
                                  body: typeof body === 'string' ? body : JSON.stringify(body) });
    const j = await r.json();
    msg.className = 'msg' + (r.ok ? '' : ' err');
    msg.textContent = r.ok ? (j.applied === false ? 'no change' : 'done') : `${r.status}: ${j.error}`;
    return r.status;
  } catch (e) { msg.className = 'msg err'; msg.textContent = String(e); return 0; }
}
$('start').addEventListener('click', () => post({ pinging: true }));
$('stop').addEventListener('click', () => post({ pinging: false }));
$('svp-push').addEventListener('click', async () => {
  const f = $('svp-file').files[0];
  if (f) await post(await f.text(), '/api/svp', 'text/plain');
});
async function checkToken() {
  // An empty change tells whether the token is accepted (200) without changing anything.
  let ok = false;
  if (token) {
    const r = await fetch('/api/control', { method: 'POST', headers: { 'Content-Type': 'application/json', Authorization: 'Bearer ' + token }, body: '{}' });
    ok = r.ok;
  }
  state.authorised = ok;
  $('auth').textContent = ok ? 'controls' : 'read-only';
  $('auth').className = 'pill ' + (ok ? 'rw' : 'ro');
  $('ro-note').classList.toggle('hidden', ok);
  for (const b of ['start', 'stop', 'svp-push']) $(b).disabled = !ok;
  buildForms();
  if (state.status) syncControls(state.status.controls);
}

// Updates
function onUpdate(u) {
  if (u.status) showStatus(u.status);
  if (u.ping) { state.ping = u.ping; addWaterfall(u.ping); }
  if (u.track) {
    const last = state.track[state.track.length - 1];
    state.track.push(u.track);
    if (state.track.length > 20000) state.track.shift();
    if (last) paintCoverage(last, u.track);
  }
  redraw();
}
let drawPending = false;
function redraw() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(() => {
    drawPending = false;
    const page = document.querySelector('.page.active').id;
    if (page === 'page-swath') drawSwath();
    else if (page === 'page-waterfall') drawWaterfall();
    else if (page === 'page-chart') drawChart();
  });
}
function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  ws.onmessage = (e) => onUpdate(JSON.parse(e.data));
  ws.onclose = () => { $('state').textContent = 'disconnected'; $('state').className = 'pill'; setTimeout(connect, 1000); };
}
async function init() {
  const [chart, track, controls, status] = await Promise.all(
    ['/api/chart', '/api/track', '/api/controls', '/api/status'].map((u) => fetch(u).then((r) => r.json())));
  state.chart = chart; state.track = track.points; state.schema = controls.schema;
  showStatus(status);
  if (chart.available) {
    const img = new Image();
    img.onload = () => { state.chartImage = img; redraw(); };
    img.src = chart.image;
  }
  await checkToken();
  connect();
  redraw();
}
window.addEventListener('resize', redraw);
$('by-quality').addEventListener('change', redraw);
init();
