// web_bench.js SITE [WxH] [FRAMES] - the frame time of the page's renderer
// (build-web/site/displace.wasm, CPU, one thread) in node's V8, the engine
// of Chromium: the built-in scene, the eye following the time, the median
// of FRAMES frames (default 30) at WxH (default 1280x720). A benchmark.
'use strict';
const fs = require('fs');
const path = require('path');
const site = path.resolve(process.argv[2] || 'build-web/site');
const [w, h] = (process.argv[3] || '1280x720').split('x').map(Number);
const frames = Number(process.argv[4] || 30);
const Displace = require(path.join(site, 'displace.js'));
// the wasm handed in: this emscripten would fetch() it, which node's fetch
// cannot do from a path
Displace({wasmBinary: fs.readFileSync(path.join(site, 'displace.wasm'))}).then((M) => {
  const why = M.cwrap('web_init', 'string', [])();
  if (why) throw new Error(why);
  const frame = M.cwrap('web_frame', 'number', ['number', 'number', 'number', 'number']);
  const times = [];
  for (let i = 0; i < frames + 2; i++) {
    const t0 = performance.now();
    if (!frame(w, h, 0.05 * i, 1)) throw new Error(M.cwrap('web_error', 'string', [])());
    if (i >= 2) times.push(performance.now() - t0);   // the first two warm the grid and the JIT
  }
  times.sort((a, b) => a - b);
  console.log(`wasm CPU renderer, ${w}x${h}, 1 thread: median ${times[frames >> 1].toFixed(2)} ms a frame ` +
              `(${frames} frames; ${M.cwrap('web_build', 'string', [])()})`);
});
