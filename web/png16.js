// png16.js - 16-bit PNGs on the page. Browsers decode a PNG to 8 bits a
// sample, which stair-steps a 16-bit height map and so its normals (33 dB
// against `displace render` on a GEBCO crop). A file of 16 bits a sample is
// read here as libpng reads it for the library (load/png.c): the chunks,
// CRCs checked (a critical chunk's bad CRC is an error, an ancillary one's
// drops that chunk), the zlib stream inflated by the browser's own zlib
// (DecompressionStream), the five row filters and Adam7 (PNG, 2nd edition,
// sections 9 and 8.2), tRNS as alpha, up to IEND; out come RGBA samples at
// 16 bits. Files of 1 to 8 bits a sample are not read here: the browser's
// decoder reads them exactly (test_web checks it), so decodePng16 returns
// null for them, as for anything that is not a PNG.
'use strict';

const PNG16_MAX_SIDE = 16384, PNG16_MAX_PIXELS = 64 * 1024 * 1024;   // the library's image limits

const CRC_TABLE = (() => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c >>> 0;
  }
  return t;
})();

function crc32(bytes, from, to) {
  let c = 0xffffffff;
  for (let i = from; i < to; i++) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

// The zlib stream inflated up to `limit` bytes (what the rows need): data
// past them is dropped, as libpng drops it (a warning there), and a stream
// that would inflate to more is not read further. Held as it comes, so a
// header that declares a large image costs nothing until its data does.
async function inflate(parts, limit) {
  const reader = new Blob(parts).stream().pipeThrough(new DecompressionStream('deflate')).getReader();
  const chunks = [];
  let n = 0;
  try {
    while (n < limit) {
      const {done, value} = await reader.read();
      if (done) break;
      chunks.push(value.subarray(0, limit - n));
      n += chunks[chunks.length - 1].length;
    }
  } catch (e) {
    throw new Error('corrupt image data');
  } finally {
    reader.cancel().catch(() => {});
  }
  if (n < limit) throw new Error('image data is truncated');
  const out = new Uint8Array(limit);
  for (let at = 0, k = 0; k < chunks.length; at += chunks[k].length, k++) out.set(chunks[k], at);
  return out;
}

// Undoes the row filters of one (sub-)image of w x h pixels of bpp bytes,
// in place in `data` from `at`; returns where the next one starts.
function unfilter(data, at, w, h, bpp) {
  const stride = w * bpp;
  for (let y = 0, prev = -1; y < h; y++) {
    const f = data[at], row = at + 1;
    if (f > 4) throw new Error(`bad filter type ${f}`);
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? data[row + i - bpp] : 0, b = prev >= 0 ? data[prev + i] : 0;
      const c = prev >= 0 && i >= bpp ? data[prev + i - bpp] : 0;
      let p;
      switch (f) {
        case 0: p = 0; break;
        case 1: p = a; break;
        case 2: p = b; break;
        case 3: p = (a + b) >> 1; break;
        default: {
          const q = a + b - c, pa = Math.abs(q - a), pb = Math.abs(q - b), pc = Math.abs(q - c);
          p = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
        }
      }
      data[row + i] = (data[row + i] + p) & 0xff;
    }
    prev = row;
    at = row + stride;
  }
  return at;
}

// Adam7: each pass's first pixel and step, in x and y
const ADAM7 = [[0, 0, 8, 8], [4, 0, 8, 8], [0, 4, 4, 8], [2, 0, 4, 4], [0, 2, 2, 4], [1, 0, 2, 2], [0, 1, 1, 2]];

// Uint8Array -> {width, height, rgba: Uint16Array} for a 16-bit PNG, null
// for any other file; throws an Error saying what is wrong with a bad one.
async function decodePng16(bytes) {
  const sig = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];
  if (bytes.length < 33 || sig.some((v, i) => bytes[i] !== v)) return null;
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (dv.getUint32(8) !== 13 || String.fromCharCode(...bytes.subarray(12, 16)) !== 'IHDR') throw new Error('no IHDR chunk first');
  if (bytes[24] !== 16) return null;
  const w = dv.getUint32(16), h = dv.getUint32(20), type = bytes[25], interlace = bytes[28];
  const channels = {0: 1, 2: 3, 4: 2, 6: 4}[type];
  if (!channels) throw new Error(`colour type ${type} with 16-bit samples is not valid PNG`);
  if (bytes[26] !== 0 || bytes[27] !== 0 || interlace > 1) throw new Error('unknown compression, filter or interlace method');
  if (w < 1 || h < 1) throw new Error('image is empty');
  if (w > PNG16_MAX_SIDE || h > PNG16_MAX_SIDE || w * h > PNG16_MAX_PIXELS)
    throw new Error(`${w}x${h} is over the image limit (16384 a side, 64 M pixels)`);

  const idat = [];
  let key = null, at = 8, ended = false;
  while (!ended) {
    if (at + 12 > bytes.length) throw new Error('file is truncated');
    const n = dv.getUint32(at), name = String.fromCharCode(...bytes.subarray(at + 4, at + 8)).replace(/[^\x20-\x7e]/g, '?');
    if (n > 0x7fffffff || at + 12 + n > bytes.length) throw new Error('file is truncated');
    const body = bytes.subarray(at + 8, at + 8 + n), critical = !(bytes[at + 4] & 0x20);
    const good = crc32(bytes, at + 4, at + 8 + n) === dv.getUint32(at + 8 + n);
    if (!good && critical) throw new Error(`${name}: CRC error`);
    if (good) {
      if (name === 'IDAT') idat.push(body);
      else if (name === 'tRNS' && n === 2 * (type === 0 ? 1 : 3) && (type === 0 || type === 2)) key = body;
      else if (name === 'IEND') ended = true;
      else if (critical && name !== 'IHDR' && name !== 'PLTE') throw new Error(`${name}: unknown critical chunk`);
    }
    at += 12 + n;
  }
  if (!idat.length) throw new Error('no image data');

  const bpp = 2 * channels;
  const passes = interlace ? ADAM7.map(([x0, y0, dx, dy]) => [x0, y0, dx, dy, Math.ceil((w - x0) / dx), Math.ceil((h - y0) / dy)])
    .map((p) => (p[4] > 0 && p[5] > 0 ? p : null)) : [[0, 0, 1, 1, w, h]];
  const size = passes.reduce((s, p) => s + (p ? p[5] * (1 + p[4] * bpp) : 0), 0);
  const data = await inflate(idat, size);

  const rgba = new Uint16Array(w * h * 4);
  const one = (o) => (data[o] << 8) | data[o + 1];
  let from = 0;
  for (const p of passes) {
    if (!p) continue;
    const [x0, y0, dx, dy, pw, ph] = p;
    unfilter(data, from, pw, ph, bpp);
    for (let j = 0; j < ph; j++) {
      const row = from + j * (1 + pw * bpp) + 1;
      for (let i = 0; i < pw; i++) {
        const s = row + i * bpp, d = 4 * ((y0 + j * dy) * w + x0 + i * dx);
        let r, g, b, a;
        if (channels <= 2) { r = g = b = one(s); a = channels === 2 ? one(s + 2) : 65535; }
        else { r = one(s); g = one(s + 2); b = one(s + 4); a = channels === 4 ? one(s + 6) : 65535; }
        if (key && (channels === 1 ? r === ((key[0] << 8) | key[1])
                                   : r === ((key[0] << 8) | key[1]) && g === ((key[2] << 8) | key[3]) && b === ((key[4] << 8) | key[5]))) a = 0;
        rgba[d] = r; rgba[d + 1] = g; rgba[d + 2] = b; rgba[d + 3] = a;
      }
    }
    from += ph * (1 + pw * bpp);
  }
  return {width: w, height: h, rgba};
}
