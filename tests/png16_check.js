// png16_check.js PNG16_JS FILE.png FILE.pam ... - web/png16.js against
// libpng: each 16-bit PNG decoded by png16.js must give the samples of
// netpbm's `pngtopam -alphapam` (libpng) of the same file, alpha included;
// a 1-8 bit PNG must give null (the browser decodes those). Exit 1 with a
// line a file on a mismatch.
'use strict';
const fs = require('fs');
const vm = require('vm');
vm.runInThisContext(fs.readFileSync(process.argv[2], 'utf8') + '\nglobalThis.decodePng16 = decodePng16;');

// A PAM's samples as RGBA (GRAYSCALE(_ALPHA), RGB(_ALPHA)), or null when
// its maxval is not 65535.
function readPam(bytes) {
  const end = bytes.indexOf('ENDHDR\n');
  const head = bytes.subarray(0, end).toString('latin1'), field = (k) => Number(head.match(new RegExp(k + ' (\\d+)'))[1]);
  const w = field('WIDTH'), h = field('HEIGHT'), depth = field('DEPTH'), max = field('MAXVAL');
  if (max !== 65535) return null;
  const px = bytes.subarray(end + 7), rgba = new Uint16Array(w * h * 4);
  for (let i = 0; i < w * h; i++) {
    const s = (k) => (px[2 * (i * depth + k)] << 8) | px[2 * (i * depth + k) + 1];
    const gray = depth <= 2, alpha = depth === 2 || depth === 4;
    rgba[4 * i] = s(0);
    rgba[4 * i + 1] = gray ? s(0) : s(1);
    rgba[4 * i + 2] = gray ? s(0) : s(2);
    rgba[4 * i + 3] = alpha ? s(depth - 1) : 65535;
  }
  return {width: w, height: h, rgba};
}

(async () => {
  let bad = 0;
  for (let k = 3; k + 1 < process.argv.length; k += 2) {
    const name = process.argv[k], want = readPam(fs.readFileSync(process.argv[k + 1]));
    let got;
    try { got = await decodePng16(new Uint8Array(fs.readFileSync(name))); } catch (e) { got = e; }
    let why = '';
    if (got instanceof Error) why = `refused: ${got.message}`;
    else if (!want) why = got ? 'read, but it is not a 16-bit PNG' : '';
    else if (!got) why = 'not read as a 16-bit PNG';
    else if (got.width !== want.width || got.height !== want.height) why = `${got.width}x${got.height}, libpng ${want.width}x${want.height}`;
    else {
      const i = got.rgba.findIndex((v, j) => v !== want.rgba[j]);
      if (i >= 0) why = `sample ${i} (pixel ${i >> 2}, channel ${i & 3}) is ${got.rgba[i]}, libpng ${want.rgba[i]}`;
    }
    console.log(`png16 ${name}: ${why || 'as libpng'}`);
    if (why) bad++;
  }
  process.exit(bad ? 1 : 0);
})();
