// app.js - the effect browser's page: the parameters as sliders, the URL
// query and scene files by the flags' names (as `displace render` and
// `--scene` read them), the loop that renders each frame with libdisplace
// (WebAssembly, displace.js) into the canvas, and the view's controls:
// Space pauses, R resets, drag orbits, the wheel zooms.
'use strict';

// The live parameters: the viewer's 17, with the flags' names. A vector
// flag (--fresnel B,S,P) is one slider a part; `part` is its index.
const PARAMS = [
  {name: 'strength', label: 'Height scale', min: 0, max: 0.1, step: 0.001, value: 0.05, unit: ''},
  {name: 'midlevel', label: 'Midlevel', min: -1, max: 1, step: 0.01, value: 0, unit: ''},
  {name: 'fresnel-bias', flag: 'fresnel', part: 0, label: 'Fresnel bias', min: -1, max: 1, step: 0.01, value: 0, unit: ''},
  {name: 'fresnel-scale', flag: 'fresnel', part: 1, label: 'Fresnel scale', min: 0, max: 4, step: 0.01, value: 1, unit: ''},
  {name: 'fresnel-power', flag: 'fresnel', part: 2, label: 'Fresnel power', min: 0.25, max: 16, step: 0.05, value: 2, unit: ''},
  {name: 'material-r', flag: 'material', part: 0, label: 'Material red', min: 0, max: 2, step: 0.01, value: 1, unit: ''},
  {name: 'material-g', flag: 'material', part: 1, label: 'Material green', min: 0, max: 2, step: 0.01, value: 0.98, unit: ''},
  {name: 'material-b', flag: 'material', part: 2, label: 'Material blue', min: 0, max: 2, step: 0.01, value: 0.53, unit: ''},
  {name: 'cutoff', label: 'Logo cutoff', min: 0, max: 1, step: 0.01, value: 0, unit: 'alpha'},
  {name: 'env-yaw', label: 'Env yaw', min: -360, max: 360, step: 1, value: 0, unit: 'deg'},
  {name: 'rotate-pitch', flag: 'rotate', part: 0, label: 'Pitch', min: -180, max: 180, step: 1, value: 0, unit: 'deg'},
  {name: 'rotate-yaw', flag: 'rotate', part: 1, label: 'Yaw', min: -180, max: 180, step: 1, value: 0, unit: 'deg'},
  {name: 'rotate-roll', flag: 'rotate', part: 2, label: 'Roll', min: -180, max: 180, step: 1, value: 0, unit: 'deg'},
  {name: 'fov', label: 'Field of view', min: 5, max: 150, step: 1, value: 60, unit: 'deg'},
  {name: 'time', label: 'Time', min: 0, max: 120, step: 0.01, value: 0, unit: 's'},
  {name: 'pulse', label: 'Pulse', min: 0, max: 600, step: 1, value: 0, unit: 'bpm'},
  {name: 'background', label: 'Background', min: 0, max: 1, step: 1, value: 0, unit: '0 colour, 1 env'},
];

const $ = (id) => document.getElementById(id);
const view = $('view');
const state = {paused: false, time: 0, width: 640, height: 360, orbit: null, drag: null, dirty: true, backend: 'gl'};
let lib = null;

function say(text) { $('message').textContent = text; }

function param(name) { return PARAMS.find((p) => p.name === name); }

// Sets a parameter (slider, library and, for time, the clock); a value out
// of its slider's range is kept (the library checks what it can take).
function set(p, v) {
  p.value = v;
  const input = document.querySelector(`input[name="${p.name}"]`);
  if (input) { input.value = v; input.nextElementSibling.value = format(p, v); }
  if (p.name === 'time') state.time = v;
  else if (lib) lib.set(p.name, v);
  state.dirty = true;
}

function format(p, v) { return (p.step < 1 ? v.toFixed(p.step < 0.01 ? 3 : 2) : String(v)) + (p.unit && p.unit.length < 6 ? ' ' + p.unit : ''); }

function buildSliders() {
  const box = $('sliders');
  for (const p of PARAMS) {
    const row = document.createElement('div');
    row.className = 'row';
    row.innerHTML = `<label for="s-${p.name}">${p.label}</label>` +
      `<input type="range" id="s-${p.name}" name="${p.name}" min="${p.min}" max="${p.max}" step="${p.step}" value="${p.value}">` +
      `<output for="s-${p.name}">${format(p, p.value)}</output>` +
      `<span class="range">${p.min} .. ${p.max}${p.unit ? ' ' + p.unit : ''}</span>`;
    box.appendChild(row);
    row.querySelector('input').addEventListener('input', (e) => set(p, parseFloat(e.target.value)));
  }
}

// The query and scene files: a key is a flag's name (or a slider's); a
// vector flag takes B,S,P (an array in JSON). Bad values are skipped key by
// key, with a message naming each.
const named = [];   // the images the query or a scene file names, read once the library is there

function applySettings(entries) {
  const bad = [];
  for (const [key, raw] of entries) {
    const value = Array.isArray(raw) ? raw.join(',') : String(raw);
    if (key === 'size') {
      const m = /^(\d+)x(\d+)$/.exec(value);
      if (m && +m[1] >= 1 && +m[1] <= 4096 && +m[2] >= 1 && +m[2] <= 4096) { state.width = +m[1]; state.height = +m[2]; }
      else bad.push(key);
      continue;
    }
    if (key === 'pause') { state.paused = value !== '0' && value !== 'false'; continue; }
    if (key === 'backend') { if (value === 'gl' || value === 'cpu') state.backend = value; else bad.push(key); continue; }
    if (key === 'dump' || key === 'bench') continue;
    if (KINDS.includes(key)) { named.push([KINDS.indexOf(key), value]); continue; }
    if (key === 'background') {
      if (value === 'env' || value === '1') set(param('background'), 1);
      else if (value === '0' || value === 'colour') set(param('background'), 0);
      else bad.push(key);
      continue;
    }
    const parts = PARAMS.filter((p) => p.flag === key);
    if (parts.length) {
      const v = value.split(',').map(Number);
      if (v.length === parts.length && v.every(Number.isFinite)) parts.forEach((p) => set(p, v[p.part]));
      else bad.push(key);
      continue;
    }
    const p = param(key);
    const v = Number(value);
    if (p && value.trim() !== '' && Number.isFinite(v)) set(p, v);
    else bad.push(key);
  }
  if (bad.length) say('ignored: ' + bad.map((k) => `${k} (not a valid value)`).join(', '));
  return bad.length;
}

// The scene as a --scene file: the flags' names, vectors as arrays.
function sceneJSON() {
  const out = {size: `${state.width}x${state.height}`};
  if (state.backend === 'gl') out.backend = 'gl';
  for (const p of PARAMS) {
    if (p.name === 'background') { if (p.value >= 1) out.background = 'env'; continue; }
    if (p.name === 'pulse' && !(p.value > 0)) continue;   /* no pulse: --pulse takes (0, 1000] */
    if (p.flag) { (out[p.flag] = out[p.flag] || [])[p.part] = p.value; continue; }
    out[p.name] = p.name === 'time' ? Math.round(state.time * 1000) / 1000 : p.value;
  }
  if (state.orbit) out.eye = eye();
  return JSON.stringify(out, null, 2) + '\n';
}

function download(name, blob) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

// ---- the orbit: the eye of time t (SPEC 4) until the view is dragged ----

function eyeOfTime(t) { return [1.25 * Math.sin(t), 1.25 * Math.cos(t / 2), 1.5]; }

function eye() {
  const o = state.orbit;
  return [o.dist * Math.cos(o.pitch) * Math.sin(o.yaw), o.dist * Math.sin(o.pitch), o.dist * Math.cos(o.pitch) * Math.cos(o.yaw)];
}

function startOrbit() {
  if (state.orbit) return;
  const [x, y, z] = eyeOfTime(state.time), dist = Math.hypot(x, y, z);
  state.orbit = {dist, yaw: Math.atan2(x, z), pitch: Math.asin(y / dist)};
}

function reset() {
  state.orbit = null;
  lib.reset();
  for (const p of PARAMS) set(p, p.initial);
}

// ---- files: .hdr by the library's own decoder, 16-bit PNGs by png16.js,
// other PNGs and JPEG by the browser into RGBA8 ----

const KINDS = ['height', 'logo', 'env'];

const tooLarge = (w, h) => w > 16384 || h > 16384 || w * h > 64 * 1024 * 1024;
const LIMIT = 'is over the image limit (16384 a side, 64 M pixels)';

// The image in file (its bytes) into slot kind: what was read, or an
// Error saying why not (the slot keeps its image then).
async function decodeInto(kind, file, bytes) {
  const check = (why) => { if (why) throw new Error(why); };
  if (/\.hdr$/i.test(file.name)) {
    check(lib.hdr(kind, bytes, file.name));
    return 'read (Radiance HDR)';
  }
  const png16 = await decodePng16(bytes);
  if (png16) {
    check(lib.image(kind, png16.width, png16.height, png16.rgba));
    return `${png16.width}x${png16.height}, 16 bits`;
  }
  // a PNG's size from its header, before the browser decodes a bomb
  const head = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (bytes.length >= 24 && head.getUint32(0) === 0x89504e47 && tooLarge(head.getUint32(16), head.getUint32(20)))
    throw new Error(`${head.getUint32(16)}x${head.getUint32(20)} ${LIMIT}`);
  const bitmap = await createImageBitmap(file, {premultiplyAlpha: 'none', colorSpaceConversion: 'none'});
  if (tooLarge(bitmap.width, bitmap.height)) throw new Error(`${bitmap.width}x${bitmap.height} ${LIMIT}`);
  const c = new OffscreenCanvas(bitmap.width, bitmap.height), g = c.getContext('2d');
  g.drawImage(bitmap, 0, 0);
  check(lib.image(kind, bitmap.width, bitmap.height, g.getImageData(0, 0, bitmap.width, bitmap.height).data));
  return `${bitmap.width}x${bitmap.height}`;
}

async function loadImage(kind, file) {
  try {
    say(`${file.name}: ${await decodeInto(kind, file, new Uint8Array(await file.arrayBuffer()))}`);
    state.dirty = true;
  } catch (e) {
    say(`${file.name}: not used (${e.message || e}); the previous image stays`);
  }
}

let pending = 0;   // named images still being read: ?dump waits for them

function loadAllNamed() {
  for (const [kind, name] of named.splice(0)) {
    pending++;
    loadNamed(kind, name).finally(() => { pending--; state.dirty = true; });
  }
}

// ?height=NAME (logo, env): a file of the site itself, by a relative name
async function loadNamed(kind, name) {
  const url = new URL(name, location.href);
  if (url.origin !== location.origin) { say(`${KINDS[kind]}: ${name}: only the site's own files are read`); return; }
  try {
    const r = await fetch(url);
    if (!r.ok) throw new Error(`HTTP ${r.status}`);
    const blob = await r.blob();
    await loadImage(kind, new File([blob], url.pathname.split('/').pop()));
  } catch (e) {
    say(`${KINDS[kind]}: ${name}: not read (${e.message || e})`);
  }
}

// ---- the library ----

async function start() {
  const M = await Displace();
  const init = M.cwrap('web_init', 'string', ['number']);
  const frame = M.cwrap('web_frame', 'number', ['number', 'number', 'number', 'number', 'number']);
  const image = M.cwrap('web_image', 'string', ['number', 'number', 'number', 'number', 'number']);
  const device = M.cwrap('web_device', 'string', ['number']);
  const shader = M.cwrap('web_shader', 'string', ['number']);
  lib = {
    set: M.cwrap('web_set', 'number', ['string', 'number']),
    reset: M.cwrap('web_reset', null, []),
    error: M.cwrap('web_error', 'string', []),
    hdr(kind, bytes, name) {
      const p = M._malloc(bytes.length);
      M.HEAPU8.set(bytes, p);
      const r = M.cwrap('web_hdr', 'string', ['number', 'number', 'number', 'string'])(kind, p, bytes.length, name);
      M._free(p);
      return r;
    },
    image(kind, w, h, px) {
      const p = M._malloc(px.byteLength);
      if (!p) return 'out of memory';
      M.HEAPU8.set(new Uint8Array(px.buffer, px.byteOffset, px.byteLength), p);
      const r = image(kind, w, h, px.BYTES_PER_ELEMENT * 8, p);
      M._free(p);
      return r;
    },
    frame(w, h, t, follow) {
      const p = frame(w, h, t, follow, state.backend === 'gl' ? 1 : 0);
      return p ? new Uint8ClampedArray(M.HEAPU8.buffer, p, w * h * 4) : null;
    },
  };
  const why = init(0);
  if (why) { say('renderer: ' + why); return; }
  // WebGL2 where the browser has it; the CPU renderer (wasm) otherwise
  const glWhy = init(1);
  if (glWhy) {
    if (state.backend === 'gl') say(`WebGL2: ${glWhy}; the CPU renderer (wasm) draws`);
    state.backend = 'cpu';
    $('backend').querySelector('option[value=gl]').disabled = true;
  }
  const build = M.cwrap('web_build', 'string', [])();
  const showBackend = () => {
    $('backend').value = state.backend;
    $('shader').textContent = state.backend === 'gl'
      ? `WebGL2 on ${device(1)}: the GL backend's GLSL, after its #version 300 es line and the variant's defines.\n\n` +
        `// vertex stage (SPEC 5)\n${shader(0)}\n// pixel stage (SPEC 6, 7)\n${shader(1)}`
      : `CPU renderer, WebAssembly SIMD128, one thread (${build}): the vertex stage (SPEC 5), binning, tile ` +
        'rasterisation and deferred shading (SPEC 6, 7) in C, src/vertex, src/bin, src/raster, src/shade; ' +
        'no shader runs. Choose WebGL2 for the GLSL.';
  };
  $('backend').onchange = (e) => { state.backend = e.target.value; avg = 0; showBackend(); state.dirty = true; };
  showBackend();
  for (const p of PARAMS) if (p.name !== 'time') lib.set(p.name, p.value);
  loadAllNamed();
  if (query.has('bench')) bench(Number(query.get('bench')) || 20);
  requestAnimationFrame(loop);
}

let last = 0, avg = 0, interval = 0;
function loop(now) {
  const dt = last ? (now - last) / 1000 : 0;
  last = now;
  if (dt > 0 && !state.paused) interval = interval ? 0.9 * interval + 0.1 * dt * 1000 : dt * 1000;
  if (!state.paused && dt > 0) { state.time += Math.min(dt, 0.25); set(param('time'), state.time); }
  if (state.dirty || !state.paused) draw();
  requestAnimationFrame(loop);
}

function draw() {
  state.dirty = false;
  if (view.width !== state.width || view.height !== state.height) { view.width = state.width; view.height = state.height; }
  if (state.orbit) { const e = eye(); lib.set('eye-x', e[0]); lib.set('eye-y', e[1]); lib.set('eye-z', e[2]); }
  const t0 = performance.now();
  const px = lib.frame(state.width, state.height, state.time, state.orbit ? 0 : 1);
  const ms = performance.now() - t0;
  if (!px) { say('render: ' + lib.error()); return; }
  view.getContext('2d').putImageData(new ImageData(px, state.width, state.height), 0, 0);
  avg = avg ? 0.9 * avg + 0.1 * ms : ms;
  const rate = state.paused ? 'paused' : `${(interval > 0 ? 1000 / interval : 0).toFixed(1)} fps`;
  $('fps').textContent = `${rate}, ${avg.toFixed(2)} ms a frame (${state.width}x${state.height}, ` +
    `${state.backend === 'gl' ? 'WebGL2' : 'CPU, wasm'})`;
  if (query.has('dump') && !pending) dump();
}

// ?bench=N: N frames at the page's size on each renderer there is, the
// eye following the time; the median frame time of each into #bench.
function bench(n) {
  const out = [];
  for (const b of ['gl', 'cpu']) {
    if (b === 'gl' && $('backend').querySelector('option[value=gl]').disabled) continue;
    const was = state.backend, times = [];
    state.backend = b;
    for (let i = 0; i < n + 2; i++) {
      const t0 = performance.now();
      if (!lib.frame(state.width, state.height, 0.05 * i, 1)) break;
      if (i >= 2) times.push(performance.now() - t0);
    }
    state.backend = was;
    times.sort((x, y) => x - y);
    if (times.length) out.push(`${b === 'gl' ? 'WebGL2' : 'CPU (wasm)'}: median ${times[times.length >> 1].toFixed(2)} ms`);
  }
  const d = document.createElement('pre');
  d.id = 'bench';
  d.textContent = `${state.width}x${state.height}, ${n} frames: ${out.join(', ')}`;
  document.body.appendChild(d);
}

// ?dump=1 (for scripts and tests): the frame as a PNG data URL in #dump,
// the scene file in #dump-scene, each frame.
function dump() {
  for (const [id, text] of [['dump', view.toDataURL('image/png')], ['dump-scene', sceneJSON()]]) {
    let d = $(id);
    if (!d) { d = document.createElement('pre'); d.id = id; d.hidden = true; document.body.appendChild(d); }
    d.textContent = text;
  }
}

// ---- controls ----

const query = new URLSearchParams(location.search);
for (const p of PARAMS) p.initial = p.value;
buildSliders();
applySettings(query.entries());
for (const p of PARAMS) p.initial = p.value;

document.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement && e.target.type !== 'range') return;
  if (e.code === 'Space') { state.paused = !state.paused; e.preventDefault(); }
  else if (e.key === 'r' || e.key === 'R') reset();
});
$('pause').onclick = () => { state.paused = !state.paused; };
$('reset').onclick = () => reset();
$('screenshot').onclick = () => view.toBlob((b) => download('displace.png', b), 'image/png');
$('save').onclick = () => download('scene.json', new Blob([sceneJSON()], {type: 'application/json'}));
$('load').onchange = async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  try {
    if (!applySettings(Object.entries(JSON.parse(await f.text())))) say(`${f.name}: scene read`);
    state.dirty = true;
  } catch (err) { say(`${f.name}: not a scene file (${err.message})`); }
  loadAllNamed();
};
['height', 'logo', 'env'].forEach((k, kind) => { $('file-' + k).onchange = (e) => e.target.files[0] && loadImage(kind, e.target.files[0]); });
view.addEventListener('dragover', (e) => e.preventDefault());
view.addEventListener('drop', (e) => { e.preventDefault(); const f = e.dataTransfer.files[0]; if (f) loadImage(0, f); });
view.addEventListener('pointerdown', (e) => { startOrbit(); state.drag = [e.clientX, e.clientY]; view.setPointerCapture(e.pointerId); });
view.addEventListener('pointerup', () => { state.drag = null; });
view.addEventListener('pointermove', (e) => {
  if (!state.drag) return;
  const o = state.orbit;
  o.yaw -= (e.clientX - state.drag[0]) * 0.01;
  o.pitch = Math.max(-1.5, Math.min(1.5, o.pitch + (e.clientY - state.drag[1]) * 0.01));
  state.drag = [e.clientX, e.clientY];
  state.dirty = true;
});
view.addEventListener('wheel', (e) => {
  e.preventDefault();
  startOrbit();
  state.orbit.dist = Math.max(0.3, Math.min(10, state.orbit.dist * Math.exp(e.deltaY * 0.001)));
  state.dirty = true;
}, {passive: false});

start().catch((e) => say('could not start: ' + (e.message || e)));
