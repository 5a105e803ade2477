// The checks of a keypose HTML report in a real browser, shared by the browser drivers
// (chromium.mjs: Debian chromium through playwright-core; firefox.mjs: Debian firefox-esr through
// puppeteer-core over WebDriver BiDi). Each driver opens its browser and passes a small adapter
// (see runChecks) so that both browsers are held to exactly the same checks: no console error, no
// page error, no network request, key markers equal to the keys of `keypose extract --json`,
// clicking a marker moves the player there, scrubbing and playing move it, and the screenshots
// are not blank.
import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import { pathToFileURL } from 'node:url';

// Parses `node DRIVER.mjs REPORT.html EXTRACT.json OUT_DIR`; exits 2 on a usage error.
export function parseArgs(driverName) {
  const [reportPath, extractPath, outDir] = process.argv.slice(2);
  if (!reportPath || !extractPath || !outDir) {
    console.error(`usage: node ${driverName} REPORT.html EXTRACT.json OUT_DIR`);
    process.exit(2);
  }
  return { reportPath, extractPath, outDir };
}

// Minimal PNG decoder (8-bit RGB/RGBA, as chromium and firefox write screenshots): returns
// {width, height, channels, pixels}. Throws on anything else.
export function decodePng(buf) {
  const sig = Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
  if (!buf.subarray(0, 8).equals(sig)) throw new Error('not a PNG');
  let off = 8, width = 0, height = 0, depth = 0, type = 0, interlace = 0;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off);
    const kind = buf.toString('latin1', off + 4, off + 8);
    const data = buf.subarray(off + 8, off + 8 + len);
    if (kind === 'IHDR') {
      width = data.readUInt32BE(0); height = data.readUInt32BE(4); depth = data[8]; type = data[9];
      interlace = data[12];
    } else if (kind === 'IDAT') {
      idat.push(data);
    }
    off += 12 + len;
  }
  if (depth !== 8 || (type !== 2 && type !== 6) || interlace !== 0) {
    throw new Error(`unsupported PNG depth ${depth} type ${type} interlace ${interlace}`);
  }
  const channels = type === 6 ? 4 : 3;
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const pixels = Buffer.alloc(stride * height);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; ++x) {
      const a = x >= channels ? pixels[y * stride + x - channels] : 0;
      const b = y > 0 ? pixels[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? pixels[(y - 1) * stride + x - channels] : 0;
      let v = line[x];
      if (filter === 1) v += a;
      else if (filter === 2) v += b;
      else if (filter === 3) v += (a + b) >> 1;
      else if (filter === 4) {
        const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      pixels[y * stride + x] = v & 0xff;
    }
  }
  return { width, height, channels, pixels };
}

// Distinct colours and the share of pixels that are not the background (white).
export function pixelStats(png) {
  const colours = new Set();
  let ink = 0;
  const n = png.width * png.height;
  for (let i = 0; i < n; ++i) {
    const o = i * png.channels;
    const r = png.pixels[o], g = png.pixels[o + 1], b = png.pixels[o + 2];
    colours.add((r << 16) | (g << 8) | b);
    if (r < 235 || g < 235 || b < 235) ++ink;
  }
  return { colours: colours.size, inkShare: ink / n };
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// Waits up to timeoutMs for predicate() to be true (polling); returns its last value. Used only
// where the browser delivers something asynchronously (events reaching the driver).
async function eventually(predicate, timeoutMs = 3000) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const ok = predicate();
    if (ok || Date.now() > end) return ok;
    await sleep(50);
  }
}

// Runs every check against an open browser page and returns the list of failed checks (empty
// when all passed). `b` is the driver's adapter:
//   name                          browser name and version, for the log
//   consoleErrors, pageErrors     arrays the driver fills from its console-error / page-error events
//   requests                      array of every request URL the driver saw
//   goto(url)                     navigates and resolves after the load event
//   waitFor(selector, timeoutMs)  resolves when selector matches
//   evaluate(fn, arg)             runs fn(arg) in the page, resolves to its (serialisable) result
//   clickNth(selector, i)         a real (trusted) mouse click on the i-th match
//   screenshotElement(selector, file), screenshotPage(file)   write a PNG, resolve to its bytes
export async function runChecks(b, { reportPath, extractPath, outDir }) {
  const expected = JSON.parse(fs.readFileSync(extractPath, 'utf8'));
  const failures = [];
  const check = (ok, what) => {
    console.log(`${ok ? 'ok' : 'FAIL'}: ${what}`);
    if (!ok) failures.push(what);
  };
  const attr = (selector, name) =>
    b.evaluate(([s, n]) => document.querySelector(s).getAttribute(n), [selector, name]);
  const text = (selector) => b.evaluate((s) => document.querySelector(s).textContent, selector);
  const frames = (selector) =>
    b.evaluate((s) => [...document.querySelectorAll(s)].map((e) => Number(e.dataset.frame)), selector);
  console.log(`browser: ${b.name}`);

  await b.goto(pathToFileURL(path.resolve(reportPath)).href);
  await b.waitFor('#player[data-ready="true"]', 20000);

  const markerFrames = await frames('.key-marker');
  check(JSON.stringify(markerFrames) === JSON.stringify(expected.keys),
        `key markers (${markerFrames.length}) equal the keys of extract --json (${expected.keys.length})`);
  const resultKeys = await b.evaluate(() => window.keypose.result.keys);
  check(JSON.stringify(resultKeys) === JSON.stringify(expected.keys), 'window.keypose.result.keys equal extract keys');
  const stripFrames = await frames('#keys .pose');
  check(JSON.stringify(stripFrames) === JSON.stringify(expected.keys), 'one strip pose per key, same frames');
  check(await attr('#player', 'data-current-frame') === String(expected.keys[0]),
        'player starts at the first key');

  // Clicking a marker moves the player to that frame (several markers, last one included).
  const picks = [...new Set([1, Math.floor(markerFrames.length / 2), markerFrames.length - 1, 0])]
    .filter((i) => i >= 0 && i < markerFrames.length);
  for (const i of picks) {
    await b.clickNth('.key-marker', i);
    const current = await attr('#player', 'data-current-frame');
    const label = await text('#frame-label');
    check(current === String(markerFrames[i]) && label.startsWith(`frame ${markerFrames[i]} `),
          `click on marker ${i} shows frame ${markerFrames[i]} (player: ${current}, label: "${label}")`);
  }

  // Scrubbing: the range input moves the player.
  const target = Math.min(10, expected.frames - 1);
  await b.evaluate((v) => {
    const el = document.querySelector('#scrub');
    el.value = String(v);
    el.dispatchEvent(new Event('input'));
  }, target);
  const scrubbed = Number(await attr('#player', 'data-current-row'));
  check(scrubbed === target, `scrubbing to row ${target} shows row ${scrubbed}`);

  // Play advances, pause stops.
  await b.evaluate(() => window.keypose.player.seek(0));
  await b.clickNth('#play', 0);
  await sleep(600);
  await b.clickNth('#play', 0);
  const played = Number(await attr('#player', 'data-current-row'));
  check(played > 0 && (await attr('#player', 'data-playing')) === 'false',
        `play advanced to row ${played} and pause stopped`);

  // A key frame in "both" mode, then screenshots that must not be blank.
  await b.clickNth('.key-marker', Math.floor(markerFrames.length / 2));
  await b.evaluate(() => window.keypose.player.seek(Math.floor(window.keypose.data.frames / 2) + 3));
  fs.mkdirSync(outDir, { recursive: true });
  const cs = pixelStats(decodePng(await b.screenshotElement('#player-canvas', path.join(outDir, 'player.png'))));
  check(cs.colours >= 8 && cs.inkShare > 0.005,
        `player screenshot is not blank (${cs.colours} colours, ${(100 * cs.inkShare).toFixed(2)} % ink)`);
  const ss = pixelStats(decodePng(await b.screenshotElement('#keys .figure', path.join(outDir, 'strip.png'))));
  check(ss.colours >= 8 && ss.inkShare > 0.005,
        `key strip screenshot is not blank (${ss.colours} colours, ${(100 * ss.inkShare).toFixed(2)} % ink)`);
  await b.screenshotPage(path.join(outDir, 'page.png'));

  const errors = [...b.consoleErrors, ...b.pageErrors];
  check(errors.length === 0, `no console error and no page error${errors.length ? ': ' + errors.join(' | ') : ''}`);
  const foreign = b.requests.filter((url) => !url.startsWith('file:') && !url.startsWith('data:'));
  check(foreign.length === 0, `no network request${foreign.length ? ': ' + foreign.join(' ') : ''}` +
        ` (${b.requests.length} file:/data: request(s) seen)`);

  // The two checks above would pass vacuously if the driver's event wiring were broken: make the
  // page log a console error and throw an uncaught error, and require both to arrive.
  const probe = 'keypose-browser-test-probe';
  await b.evaluate((p) => {
    console.error(p);
    setTimeout(() => { throw new Error(p); }, 0);
  }, probe);
  const seen = await eventually(() => b.consoleErrors.some((m) => m.includes(probe)) &&
                                      b.pageErrors.some((m) => m.includes(probe)));
  check(seen, 'the driver sees console errors and page errors (probe logged and thrown by the page)');
  return failures;
}

// The part of a driver after its browser is up, the same for both: `open()` resolves to
// { page, name, clickNth, screenshotElement, screenshotPage } (page: a playwright or puppeteer
// page, whose goto/waitForSelector/evaluate/on(...) both libraries spell alike; the rest as in
// runChecks' adapter). Wires the page's console errors, page errors and requests into the
// adapter, runs the checks with the launch and check times logged (launchStart: Date.now() before
// the launch), then always closes the browser (`close()`) and removes its profile folder
// userDataDir, and exits with the verdict (finish).
export async function runInBrowser({ open, close, userDataDir, launchStart }, args) {
  let failures;
  try {
    const { page, ...actions } = await open();
    const adapter = {
      consoleErrors: [],
      pageErrors: [],
      requests: [],
      goto: (url) => page.goto(url, { waitUntil: 'load' }),
      waitFor: (selector, timeout) => page.waitForSelector(selector, { timeout }),
      evaluate: (fn, arg) => page.evaluate(fn, arg),
      ...actions,
    };
    page.on('console', (msg) => { if (msg.type() === 'error') adapter.consoleErrors.push(msg.text()); });
    page.on('pageerror', (err) => adapter.pageErrors.push(String(err)));
    page.on('request', (req) => adapter.requests.push(req.url()));
    const checksStart = Date.now();
    console.log(`launch: ${checksStart - launchStart} ms`);
    failures = await runChecks(adapter, args);
    console.log(`checks: ${Date.now() - checksStart} ms`);
  } finally {
    await close();
    fs.rmSync(userDataDir, { recursive: true, force: true });
  }
  finish(failures);
}

// Prints the verdict line CTest matches and exits (0 pass, 1 fail).
export function finish(failures) {
  if (failures.length) {
    console.log(`browser test: ${failures.length} failure(s)`);
    process.exit(1);
  }
  console.log('browser test: all checks passed');
  process.exit(0);
}
