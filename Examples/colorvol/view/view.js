// colorvol view: the page. Its state becomes the query of /render, whose parameters are
// colorvol render's options; the server renders, this page shows and steers.
'use strict';

const $ = (id) => document.getElementById(id);
const info = { size: [1, 1, 1], center: [0, 0, 0], halfExtent: [1, 1, 1], maxPixels: 2048 * 2048 };
const state = {
  tf: 'luv-grad', scale: 0.025, exponent: 1, background: 'medium', color: '#ffffff', tolerance: 12,
  shading: true, shadows: false, perspective: false, sampleDistance: '',
  view: [-1, 0, 0], up: [0, 0, 1], zoom: 1,
  crop: false, cropBox: [0, 0, 0, 0, 0, 0],
  clip: false, clipAxis: 'view', clipFlip: false, clipOffset: 0,
};
const defaultScales = {};
// What the tests and the buttons read: the last full-quality frame and its query.
const shown = { fullQuery: '', fullBlob: null, fullUrl: '', frames: 0, fullFrames: 0, errors: 0, command: '' };
window.colorvolView = { state, shown, render: () => requestFrame('full') };

// ---- vectors ----
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const scaled = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const plus = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const unit = (a) => { const n = Math.hypot(a[0], a[1], a[2]); return n > 0 ? scaled(a, 1 / n) : a; };
// Rodrigues: v rotated by angle about the unit axis.
const rotated = (v, axis, angle) => {
  const c = Math.cos(angle), s = Math.sin(angle);
  return plus(plus(scaled(v, c), scaled(cross(axis, v), s)), scaled(axis, dot(axis, v) * (1 - c)));
};
// Six decimals, no trailing zeros (never an exponent: the smallest is 0.000001).
const fixed = (v) => v.map((x) => String(Number((Math.abs(x) < 5e-7 ? 0 : x).toFixed(6)))).join(',');
const number = (x) => String(Number(Number(x).toPrecision(6)));

// ---- the query ----
function rgbOf(hex) {
  const n = parseInt(hex.slice(1), 16);
  return [(n >> 16) & 255, (n >> 8) & 255, n & 255].join(',');
}

function frameSize() {
  const v = $('viewport');
  let w = Math.max(16, Math.floor(v.clientWidth)), h = Math.max(16, Math.floor(v.clientHeight));
  const over = Math.sqrt((w * h) / info.maxPixels);
  if (over > 1) { w = Math.floor(w / over); h = Math.floor(h / over); }
  return w + 'x' + h;
}

function clipPlane() {
  const axes = { x: [1, 0, 0], y: [0, 1, 0], z: [0, 0, 1] };
  let n = state.clipAxis === 'view' ? unit(state.view) : axes[state.clipAxis];
  if (state.clipFlip) n = scaled(n, -1);
  const reach = Math.abs(n[0]) * info.halfExtent[0] + Math.abs(n[1]) * info.halfExtent[1] +
    Math.abs(n[2]) * info.halfExtent[2];
  const p = plus(info.center, scaled(n, state.clipOffset * reach));
  return fixed(p) + ',' + fixed(n);
}

function query() {
  const q = new URLSearchParams();
  q.set('tf', state.tf);
  q.set('scale', number(state.scale));
  q.set('exponent', number(state.exponent));
  q.set('background', state.background === 'color' ? rgbOf(state.color) : state.background);
  q.set('background-tolerance', number(state.tolerance));
  q.set('view', fixed(state.view));
  q.set('up', fixed(state.up));
  q.set('size', frameSize());
  q.set('zoom', number(state.zoom));
  if (state.perspective) q.set('perspective', 'on');
  if (state.sampleDistance !== '') q.set('sample-distance', number(state.sampleDistance));
  q.set('shading', state.shading ? 'on' : 'off');
  q.set('shadows', state.shadows ? 'on' : 'off');
  if (state.crop) q.set('crop', state.cropBox.join(','));
  if (state.clip) q.set('clip', clipPlane());
  return q;
}

const opacityKeys = ['tf', 'scale', 'exponent', 'background', 'background-tolerance'];
function opacityQuery(q) {
  const o = new URLSearchParams();
  for (const k of opacityKeys) o.set(k, q.get(k));
  return o.toString();
}

// ---- frames: one request in flight; the newest state wins ----
let inflight = null;       // {controller, quality}
let wanted = null;         // the quality asked for while one was in flight
let histogramFor = '';

function status(text, error) {
  $('status').textContent = text;
  $('status').className = error ? 'error' : '';
}

function requestFrame(quality) {
  if (inflight) {
    if (quality === 'full' || inflight.quality === 'full') {
      // A full frame replaces whatever runs: the server cancels the older render.
      inflight.controller.abort();
    } else {
      wanted = 'coarse'; // while dragging: the next coarse frame once this one is shown
      return;
    }
  }
  wanted = null;
  const q = query();
  q.set('quality', quality);
  const controller = new AbortController();
  const mine = { controller, quality };
  inflight = mine;
  fetch('/render?' + q.toString(), { signal: controller.signal })
    .then(async (r) => {
      if (r.status === 409) return; // superseded: a newer frame is coming
      if (!r.ok) { shown.errors++; status(await r.text(), true); return; }
      const blob = await r.blob();
      show(blob, quality, q, r.headers.get('X-Colorvol-Milliseconds'), r.headers.get('X-Colorvol-Size'));
    })
    .catch((e) => { if (e.name !== 'AbortError') { shown.errors++; status(String(e), true); } })
    .finally(() => {
      if (inflight === mine) {
        inflight = null;
        if (wanted) requestFrame(wanted);
      }
    });
}

function show(blob, quality, q, ms, size) {
  const url = URL.createObjectURL(blob);
  const img = $('frame');
  const old = img.dataset.url;
  img.src = url;
  img.dataset.url = url;
  if (old && old !== shown.fullUrl) URL.revokeObjectURL(old);
  shown.frames++;
  status(`${quality} ${size} in ${Math.round(Number(ms))} ms`, false);
  if (quality !== 'full') return;
  q.delete('quality');
  if (shown.fullUrl && shown.fullUrl !== url) URL.revokeObjectURL(shown.fullUrl);
  shown.fullUrl = url;
  shown.fullBlob = blob;
  shown.fullQuery = q.toString();
  shown.fullFrames++;
  fetch('/command?' + shown.fullQuery).then((r) => r.text()).then((t) => {
    shown.command = t.trim();
    $('command').value = shown.command;
  });
  const oq = opacityQuery(q);
  if (oq !== histogramFor) {
    histogramFor = oq;
    fetch('/histogram?' + oq).then((r) => (r.ok ? r.json() : null)).then((h) => h && drawHistogram(h));
  }
}

let fullTimer = 0;
function settle(delay) {
  clearTimeout(fullTimer);
  fullTimer = setTimeout(() => requestFrame('full'), delay);
}

// ---- the histogram ----
function drawHistogram(h) {
  const c = $('histogram'), g = c.getContext('2d');
  g.clearRect(0, 0, c.width, c.height);
  const top = Math.max(1, ...h.bins.map((b) => Math.log10(1 + b)));
  const w = c.width / h.bins.length;
  g.fillStyle = '#7ab';
  h.bins.forEach((b, i) => {
    const bh = (Math.log10(1 + b) / top) * (c.height - 12);
    g.fillRect(i * w, c.height - 10 - bh, Math.max(1, w - 1), bh);
  });
  g.fillStyle = '#888';
  g.font = '10px sans-serif';
  g.fillText('0', 0, c.height - 1);
  g.fillText('opacity', c.width / 2 - 16, c.height - 1);
  g.fillText('1', c.width - 6, c.height - 1);
  const all = h.transparent + h.bins.reduce((a, b) => a + b, 0);
  $('histogram-note').textContent = `${(100 * h.transparent / Math.max(1, all)).toFixed(1)}% of the voxels ` +
    `transparent; the rest by opacity, log counts${h.sampled ? ' (8 slices sampled)' : ''}`;
}

// ---- the trackball and the wheel ----
let drag = null;
function rotate(dx, dy) {
  const v = $('viewport');
  const f = unit(state.view);
  const right = unit(cross(f, state.up));
  const up = cross(right, f);
  const length = Math.hypot(dx, dy);
  if (length === 0) return;
  // The object turns with the pointer: the camera turns the other way about the same axis.
  const axis = unit(plus(scaled(up, dx), scaled(right, dy)));
  const angle = (Math.PI * length) / Math.max(100, v.clientHeight);
  state.view = unit(rotated(f, axis, -angle));
  state.up = unit(rotated(up, axis, -angle));
}

function setupPointer() {
  const v = $('viewport');
  v.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY };
    v.setPointerCapture(e.pointerId);
    v.classList.add('dragging');
  });
  v.addEventListener('pointermove', (e) => {
    if (!drag) return;
    rotate(e.clientX - drag.x, e.clientY - drag.y);
    drag = { x: e.clientX, y: e.clientY };
    requestFrame('coarse');
  });
  const end = () => {
    if (!drag) return;
    drag = null;
    v.classList.remove('dragging');
    settle(0);
  };
  v.addEventListener('pointerup', end);
  v.addEventListener('pointercancel', end);
  v.addEventListener('wheel', (e) => {
    e.preventDefault();
    state.zoom = Math.min(50, Math.max(0.05, state.zoom * Math.exp(-e.deltaY * 0.0015)));
    requestFrame('coarse');
    settle(250);
  }, { passive: false });
  window.addEventListener('resize', () => settle(200));
}

// ---- the controls ----
function cropRanges() {
  const box = $('crop-ranges');
  box.textContent = '';
  ['x', 'y', 'z'].forEach((name, k) => {
    const row = document.createElement('div');
    row.className = 'range';
    const label = document.createElement('span');
    label.textContent = name;
    const value = document.createElement('span');
    const lo = document.createElement('input'), hi = document.createElement('input');
    for (const [input, end] of [[lo, 0], [hi, 1]]) {
      input.type = 'range';
      input.min = info.index[k];
      input.max = info.index[k] + info.size[k] - 1;
      input.step = 1;
      input.id = `crop-${name}${end}`;
      input.value = state.cropBox[k + 3 * end];
      input.addEventListener('input', () => {
        state.cropBox[k + 3 * end] = Number(input.value);
        const a = state.cropBox[k], b = state.cropBox[k + 3];
        value.textContent = `${Math.min(a, b)}–${Math.max(a, b)}`;
        if (state.crop) { requestFrame('coarse'); settle(250); }
      });
    }
    value.textContent = `${state.cropBox[k]}–${state.cropBox[k + 3]}`;
    row.append(label, lo, hi, value);
    box.append(row);
  });
}

function bind(id, key, read, live) {
  const el = $(id);
  el.addEventListener(live ? 'input' : 'change', () => {
    state[key] = read(el);
    if (live) { requestFrame('coarse'); settle(250); } else { requestFrame('full'); }
  });
}

function setupControls() {
  const tf = $('tf');
  for (const t of info.transferFunctions) {
    defaultScales[t.name] = t.scale;
    const o = document.createElement('option');
    o.value = t.name;
    o.textContent = t.name;
    tf.append(o);
  }
  tf.value = state.tf;
  tf.addEventListener('change', () => {
    state.tf = tf.value;
    state.scale = defaultScales[state.tf];
    $('scale').value = number(state.scale);
    $('scale-slider').value = Math.log10(Math.max(1e-4, state.scale));
    requestFrame('full');
  });
  $('scale').value = number(state.scale);
  $('scale-slider').value = Math.log10(Math.max(1e-4, state.scale));
  $('scale').addEventListener('change', () => {
    state.scale = Math.max(0, Number($('scale').value) || 0);
    $('scale-slider').value = Math.log10(Math.max(1e-4, state.scale));
    requestFrame('full');
  });
  $('scale-slider').addEventListener('change', () => {
    state.scale = Number(Math.pow(10, Number($('scale-slider').value)).toPrecision(4));
    $('scale').value = number(state.scale);
    requestFrame('full');
  });
  $('exponent').value = state.exponent;
  bind('exponent', 'exponent', (el) => Math.max(0.05, Number(el.value) || 1), false);
  if (state.background !== 'color' && ![...$('background').options].some((o) => o.value === state.background)) {
    const o = document.createElement('option'); // a sample:X,Y,W,H of the command line
    o.value = o.textContent = state.background;
    $('background').append(o);
  }
  $('background').value = state.background;
  $('color').value = state.color;
  bind('background', 'background', (el) => el.value, false);
  $('color').addEventListener('change', () => {
    state.color = $('color').value;
    state.background = 'color';
    $('background').value = 'color';
    requestFrame('full');
  });
  $('tolerance').value = state.tolerance;
  bind('tolerance', 'tolerance', (el) => Math.max(0, Number(el.value) || 0), false);
  for (const key of ['shading', 'shadows', 'perspective']) {
    $(key).checked = state[key];
    bind(key, key, (el) => el.checked, false);
  }
  bind('sample-distance', 'sampleDistance', (el) => (el.value === '' ? '' : Math.max(0, Number(el.value))), false);
  const presets = { left: [[-1, 0, 0], [0, 0, 1]], anterior: [[0, 1, 0], [0, 0, 1]], superior: [[0, 0, -1], [0, -1, 0]] };
  for (const [name, [view, up]] of Object.entries(presets)) {
    $('view-' + name).addEventListener('click', () => { state.view = view; state.up = up; requestFrame('full'); });
  }
  $('view-reset').addEventListener('click', () => { state.zoom = 1; requestFrame('full'); });
  bind('crop', 'crop', (el) => el.checked, false);
  cropRanges();
  bind('clip', 'clip', (el) => el.checked, false);
  bind('clip-axis', 'clipAxis', (el) => el.value, false);
  bind('clip-flip', 'clipFlip', (el) => el.checked, false);
  bind('clip-offset', 'clipOffset', (el) => Number(el.value), true);
  $('copy').addEventListener('click', () => {
    $('command').select();
    if (navigator.clipboard) navigator.clipboard.writeText(shown.command).catch(() => {});
  });
  $('save').addEventListener('click', () => {
    if (!shown.fullUrl) return;
    const a = document.createElement('a');
    a.href = shown.fullUrl;
    a.download = 'colorvol-view.png';
    document.body.append(a);
    a.click();
    a.remove();
  });
}

async function start() {
  const r = await fetch('/info');
  Object.assign(info, await r.json());
  const first = info.first;
  state.tf = first.tf;
  state.scale = first.scale !== undefined ? Number(first.scale)
    : (info.transferFunctions.find((t) => t.name === first.tf) || { scale: 0.025 }).scale;
  if (first.exponent !== undefined) state.exponent = Number(first.exponent);
  if (first.background !== undefined) {
    const b = first.background;
    if (/^\d+,\d+,\d+$/.test(b)) {
      state.background = 'color';
      state.color = '#' + b.split(',').map((c) => Number(c).toString(16).padStart(2, '0')).join('');
    } else {
      state.background = b;
    }
  }
  if (first['background-tolerance'] !== undefined) state.tolerance = Number(first['background-tolerance']);
  Object.assign(state, { view: first.view, up: first.up, zoom: first.zoom, shading: first.shading,
    shadows: first.shadows, perspective: first.perspective });
  state.cropBox = [...info.index, ...info.index.map((i, k) => i + info.size[k] - 1)];
  $('input').title = info.input;
  $('input').textContent = `${info.input.split('/').pop()}: ${info.size.join(' × ')} voxels of ` +
    `${info.spacing.map((s) => number(s)).join(' × ')} mm`;
  setupControls();
  setupPointer();
  requestFrame('full');
}

start().catch((e) => status(String(e), true));
