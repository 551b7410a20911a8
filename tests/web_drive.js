// web_drive.js URL OUT_DIR STEP... - drives the page as a person would,
// in Debian's chromium, headless, through the DevTools protocol on a pipe
// (--remote-debugging-pipe: no port, no module beyond node's own). Once the
// page shows its first frame (waited for in real time, where --dump-dom's
// virtual time runs out while the browser still decodes an image), its DOM
// is written to OUT_DIR/0.dom; then each STEP is done in turn and the frame
// after it is written to OUT_DIR/N.png (N from 1), the status line to N.txt:
//   drop:FILE            FILE dropped on the view (the drag events a drop makes)
//   pick:INPUT_ID:FILE   FILE chosen in the file input #INPUT_ID
// A step is done once the status line changes. Exit 1, with a line, when
// the page does not load or a step shows no change in 60 s.
'use strict';
const {spawn} = require('child_process');
const fs = require('fs');
const path = require('path');

const [url, out, ...steps] = process.argv.slice(2);
const browser = spawn('chromium', ['--headless=new', '--no-sandbox', '--disable-gpu', '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader', `--user-data-dir=${path.join(out, 'profile')}`, '--remote-debugging-pipe',
  'about:blank'], {stdio: ['ignore', 'ignore', 'ignore', 'pipe', 'pipe']});
const toBrowser = browser.stdio[3], fromBrowser = browser.stdio[4];

let next = 1, buffered = '';
const waiting = new Map();
fromBrowser.on('data', (chunk) => {
  buffered += chunk.toString('utf8');
  for (let at; (at = buffered.indexOf('\0')) >= 0;) {
    const msg = JSON.parse(buffered.slice(0, at));
    buffered = buffered.slice(at + 1);
    const w = waiting.get(msg.id);
    if (!w) continue;
    waiting.delete(msg.id);
    if (msg.error) w.reject(new Error(`${w.method}: ${msg.error.message}`));
    else w.resolve(msg.result);
  }
});

function send(method, params = {}, sessionId) {
  const id = next++;
  toBrowser.write(JSON.stringify({id, method, params, sessionId}) + '\0');
  return new Promise((resolve, reject) => waiting.set(id, {resolve, reject, method}));
}

function fail(why) {
  console.log(`web_drive: ${why}`);
  browser.kill();
  process.exit(1);
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

(async () => {
  const {targetId} = await send('Target.createTarget', {url});
  const {sessionId} = await send('Target.attachToTarget', {targetId, flatten: true});
  const page = (method, params) => send(method, params, sessionId);
  const value = async (expr) => (await page('Runtime.evaluate', {expression: expr, returnByValue: true})).result.value;
  const status = () => value("document.getElementById('message').textContent");
  const frame = () => value("(document.getElementById('dump') || {}).textContent || ''");
  // waits until test() holds, 60 s at most
  const until = async (test, why) => {
    for (let t = 0; t < 600; t++) {
      if (await test()) return;
      await sleep(100);
    }
    fail(why);
  };
  await until(async () => (await frame()).startsWith('data:image/png'), `${url}: no frame`);
  fs.writeFileSync(path.join(out, '0.dom'), await value('document.documentElement.outerHTML'));
  await page('DOM.enable');
  for (let k = 0; k < steps.length; k++) {
    const [kind, ...rest] = steps[k].split(':');
    const before = await status(), shown = await frame();
    if (kind === 'drop') {
      const file = path.resolve(rest.join(':'));
      const box = await value("(() => { const r = document.getElementById('view').getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2]; })()");
      const data = {items: [], files: [file], dragOperationsMask: 1};
      for (const type of ['dragEnter', 'dragOver', 'drop'])
        await page('Input.dispatchDragEvent', {type, x: box[0], y: box[1], data});
    } else if (kind === 'pick') {
      const [id, ...name] = rest;
      const {root} = await page('DOM.getDocument');
      const {nodeId} = await page('DOM.querySelector', {nodeId: root.nodeId, selector: `#${id}`});
      if (!nodeId) fail(`no #${id}`);
      await page('DOM.setFileInputFiles', {nodeId, files: [path.resolve(name.join(':'))]});
    } else {
      fail(`unknown step ${steps[k]}`);
    }
    await until(async () => (await status()) !== before, `${steps[k]}: the status line stays "${before}"`);
    await until(async () => (await frame()) !== shown, `${steps[k]}: the frame stays as it was`);
    const png = (await frame()).replace(/^data:image\/png;base64,/, '');
    fs.writeFileSync(path.join(out, `${k + 1}.png`), Buffer.from(png, 'base64'));
    fs.writeFileSync(path.join(out, `${k + 1}.txt`), (await status()) + '\n');
  }
  browser.kill();
  process.exit(0);
})().catch((e) => fail(e.message));
