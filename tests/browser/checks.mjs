// The checks of a keypose HTML report in a real browser, shared by the browser drivers
// (chromium.mjs: Debian chromium through playwright-core; firefox.mjs: Debian firefox-esr through
// puppeteer-core over WebDriver BiDi). Each driver opens its browser and passes a small adapter
// (see runChecks) so that both browsers are held to exactly the same checks: no console error, no
// page error, no network request, key markers equal to the keys of `keypose extract --json`,
// clicking a marker moves the player there, scrubbing and playing move it, the screenshots are
// not blank, the player plays the reconstruction of the report's --interp, and the glTF download
// link gives the .glb of `keypose extract --write-gltf`, which the Khronos validator accepts.
import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import { execFileSync } from 'node:child_process';
import { fileURLToPath, pathToFileURL } from 'node:url';

// Parses `node DRIVER.mjs REPORT.html EXTRACT.json OUT_DIR CUBIC.html CUBIC.json CUBIC.glb
// [DENSE.html DENSE.json OTHER.json NARROW.svg]`; exits 2 on a usage error. REPORT is made with
// --interp linear (the default) and CUBIC with --interp cubic, each beside the `extract --json`
// of the same options; CUBIC.glb is `extract --interp cubic --write-gltf`. The optional four: a
// report with many keys made with `--compare` (cmu/01_06.bvh), the `extract --json` of its keys
// and of the compared method's keys at the same count, and a narrow strip of `render --view front
// --keys 5 --height 400`.
export function parseArgs(driverName) {
  const [reportPath, extractPath, outDir, cubicPath, cubicExtractPath, cubicGlbPath, densePath, denseExtractPath,
         otherExtractPath, narrowSvgPath] = process.argv.slice(2);
  if (!reportPath || !extractPath || !outDir || !cubicGlbPath || (densePath && !narrowSvgPath)) {
    console.error(`usage: node ${driverName} REPORT.html EXTRACT.json OUT_DIR CUBIC.html CUBIC.json CUBIC.glb ` +
                  '[DENSE.html DENSE.json OTHER.json NARROW.svg]');
    process.exit(2);
  }
  return { reportPath, extractPath, outDir, cubicPath, cubicExtractPath, cubicGlbPath, densePath, denseExtractPath,
           otherExtractPath, narrowSvgPath };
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

// Pixels of png within columns [x0, x1) and rows [y0, y1) whose colour is within `tolerance` per
// channel of hex '#rrggbb'.
export function countColour(png, hex, x0 = 0, x1 = png.width, y0 = 0, y1 = png.height, tolerance = 8) {
  const r0 = parseInt(hex.slice(1, 3), 16), g0 = parseInt(hex.slice(3, 5), 16), b0 = parseInt(hex.slice(5, 7), 16);
  let n = 0;
  for (let y = Math.max(0, y0); y < Math.min(png.height, y1); ++y) {
    for (let x = Math.max(0, x0); x < Math.min(png.width, x1); ++x) {
      const o = (y * png.width + x) * png.channels;
      if (Math.abs(png.pixels[o] - r0) <= tolerance && Math.abs(png.pixels[o + 1] - g0) <= tolerance &&
          Math.abs(png.pixels[o + 2] - b0) <= tolerance) ++n;
    }
  }
  return n;
}

// The figures' colours in player.js: the original thin and dark, the reconstruction wide and light,
// both blue = left, red = right, grey/black = centre.
const ORIGINAL = { left: '#1f5fb4', right: '#c62828', centre: '#303030' };
const REBUILT = { left: '#8fbff5', right: '#f5a3a3', centre: '#b0b0b0' };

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
//   download(selector, file)      optional: clicks the link and saves what the browser downloads
export async function runChecks(b, { reportPath, extractPath, outDir, cubicPath, cubicExtractPath, cubicGlbPath,
                                      densePath, denseExtractPath, otherExtractPath, narrowSvgPath }) {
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

  await playerChecks(b, check, outDir);
  await interpolationChecks(b, check, { reportPath, extractPath, cubicPath, cubicExtractPath, cubicGlbPath, outDir });
  if (densePath) {
    await denseChecks(b, check, { densePath, denseExtractPath, otherExtractPath, outDir });
    await narrowStripChecks(b, check, narrowSvgPath);
    await b.goto(pathToFileURL(path.resolve(reportPath)).href);
    await b.waitFor('#player[data-ready="true"]', 20000);
  }

  const errors = [...b.consoleErrors, ...b.pageErrors];
  check(errors.length === 0, `no console error and no page error${errors.length ? ': ' + errors.join(' | ') : ''}`);
  // blob: URLs are the page's own memory (the glTF download), not the network.
  const foreign = b.requests.filter((url) => !/^(file|data|blob):/.test(url));
  check(foreign.length === 0, `no network request${foreign.length ? ': ' + foreign.join(' ') : ''}` +
        ` (${b.requests.length} file:/data:/blob: request(s) seen)`);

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

// Chooses the mode of the player and redraws it (as a person picking it in the list does).
async function setMode(b, mode) {
  await b.evaluate((m) => {
    const el = document.querySelector('#mode');
    el.value = m;
    el.dispatchEvent(new Event('change'));
  }, mode);
}

// The player on the report already open: the canvas takes the panel's width; both figures carry
// the left/right colours, told apart (original thin and dark, reconstruction wide and light); side
// by side puts the original left and the reconstruction right.
async function playerChecks(b, check, outDir) {
  const size = await b.evaluate(() => {
    const player = document.querySelector('#player');
    const style = getComputedStyle(player);
    const inner = player.clientWidth - parseFloat(style.paddingLeft) - parseFloat(style.paddingRight);
    const canvas = document.querySelector('#player-canvas').getBoundingClientRect();
    return { inner, width: canvas.width, height: canvas.height };
  });
  check(size.width >= 0.98 * size.inner && size.height >= 320,
        `player canvas uses the panel (${size.width.toFixed(0)} x ${size.height.toFixed(0)} px of ` +
        `${size.inner.toFixed(0)} px)`);
  // A frame between keys, where the reconstruction differs from the original.
  await b.evaluate(() => {
    const keys = window.keypose.data.key_rows;
    let best = 0, gap = -1;
    for (let i = 1; i < keys.length; ++i) if (keys[i] - keys[i - 1] > gap) { gap = keys[i] - keys[i - 1]; best = i; }
    window.keypose.player.seek(Math.floor((keys[best - 1] + keys[best]) / 2));
  });
  await setMode(b, 'both');
  const both = decodePng(await b.screenshotElement('#player-canvas', path.join(outDir, 'player-both.png')));
  // The figures only: the panel titles (top 28 px) and the legend of swatches and text (bottom
  // 28 px) are left out, so that the legend's swatches cannot stand in for the figures.
  const counts = (png, x0, x1) => Object.fromEntries(
    [...Object.entries(ORIGINAL).map(([k, v]) => [`original ${k}`, countColour(png, v, x0, x1, 28, png.height - 28)]),
     ...Object.entries(REBUILT).map(([k, v]) => [`rebuilt ${k}`, countColour(png, v, x0, x1, 28, png.height - 28)])]);
  const overlaid = counts(both, 0, both.width);
  check(Object.values(overlaid).every((n) => n >= 20),
        `overlaid: both figures in their left/right colours (${JSON.stringify(overlaid)})`);
  await setMode(b, 'side');
  const side = decodePng(await b.screenshotElement('#player-canvas', path.join(outDir, 'player-side.png')));
  const half = Math.floor(side.width / 2);
  const left = counts(side, 0, half - 2), right = counts(side, half + 2, side.width);
  // (The centre grey of the reconstruction also appears where a dark line's antialiased edge
  // fades into white, so only the left and right colours must be absent from the other half.)
  const originalOnly = (c) => ['left', 'right', 'centre'].every((k) => c[`original ${k}`] >= 20) &&
                              ['left', 'right'].every((k) => c[`rebuilt ${k}`] < 20);
  const rebuiltOnly = (c) => ['left', 'right'].every((k) => c[`rebuilt ${k}`] >= 20 && c[`original ${k}`] < 20);
  check(originalOnly(left) && rebuiltOnly(right),
        `side by side: original on the left (${JSON.stringify(left)}), reconstruction on the right ` +
        `(${JSON.stringify(right)})`);
  await setMode(b, 'both');
}

// What the player of the open report shows, measured over every frame: the mean and the max over
// frames and joints (data.joints: the joint origins, as position_error counts them) of the
// distance between the points the original and the reconstructed figures are drawn from, in cm;
// the rebuilt pose at rows `rows`; the page's interpolation. It seeks like the scrub bar does.
async function shownReconstruction(b, rows) {
  return b.evaluate((wanted) => {
    const k = window.keypose, d = k.data, unit = k.result.error.unit_cm;
    let sum = 0, max = 0;
    const poses = {};
    for (let r = 0; r < d.frames; ++r) {
      k.player.seek(r);
      const a = k.player.pose('original'), c = k.player.pose('reconstructed');
      for (let j = 0; j < d.joints; ++j) {
        const dist = Math.hypot(a[j][0] - c[j][0], a[j][1] - c[j][1], a[j][2] - c[j][2]);
        sum += dist;
        if (dist > max) max = dist;
      }
      if (wanted.includes(r)) poses[r] = { original: a, reconstructed: c };
    }
    k.player.seek(0);
    return { meanCm: sum / (d.frames * d.joints) * unit, maxCm: max * unit, unit, decimals: d.decimals,
             interpolation: d.interpolation, attribute: document.querySelector('#player').dataset.interpolation,
             poses };
  }, rows);
}

// Largest distance between two poses ([x, y, z] per point).
function poseDistance(p, q) {
  let max = 0;
  for (let i = 0; i < p.length; ++i) max = Math.max(max, Math.hypot(p[i][0] - q[i][0], p[i][1] - q[i][1], p[i][2] - q[i][2]));
  return max;
}

// The Khronos glTF Validator (tests/gltf/check.mjs, node_modules from scripts/setup.sh) on file:
// {errors, warnings, messages}.
function validateGltf(file, outDir) {
  const checker = path.join(path.dirname(fileURLToPath(import.meta.url)), '..', 'gltf', 'check.mjs');
  const jobs = path.join(outDir, 'validate-jobs.json'), result = path.join(outDir, 'validate-result.json');
  fs.writeFileSync(jobs, JSON.stringify({ validate: [file] }));
  execFileSync(process.execPath, [checker, jobs, result], { stdio: ['ignore', 'ignore', 'inherit'] });
  return JSON.parse(fs.readFileSync(result, 'utf8')).validate[0];
}

// The player plays the reconstruction of the report's --interp, the one its numbers are for: a
// linear and a cubic report of the same keys, each measured over every frame as the player draws
// it, give the position_mean_cm and position_max_cm of `extract --interp X --json` (within the
// rounding of the embedded coordinates), so between keys the two players show different poses,
// by as much as keypose's two reconstructions differ; at a key both show the original. The cubic
// report's download link gives the .glb of `extract --interp cubic --write-gltf`, byte for byte,
// a valid glTF 2.0; the linear report has no link and says why.
async function interpolationChecks(b, check, { reportPath, extractPath, cubicPath, cubicExtractPath, cubicGlbPath,
                                                outDir }) {
  const pages = [
    { name: 'linear', report: reportPath, expected: JSON.parse(fs.readFileSync(extractPath, 'utf8')) },
    { name: 'cubic', report: cubicPath, expected: JSON.parse(fs.readFileSync(cubicExtractPath, 'utf8')) },
  ];
  // The middle of the longest gap between keys, and a key (the same keys in both: cosine keys do
  // not depend on the interpolation).
  const keys = pages[0].expected.keys, first = pages[0].expected.first_frame;
  check(JSON.stringify(pages[1].expected.keys) === JSON.stringify(keys), 'linear and cubic runs have the same keys');
  let gap = 1;
  for (let i = 2; i < keys.length; ++i) if (keys[i] - keys[i - 1] > keys[gap] - keys[gap - 1]) gap = i;
  const midRow = Math.floor((keys[gap - 1] + keys[gap]) / 2) - first, keyRow = keys[gap] - first;
  const shown = {};
  for (const p of pages) {
    await b.goto(pathToFileURL(path.resolve(p.report)).href);
    await b.waitFor('#player[data-ready="true"]', 20000);
    const s = await shownReconstruction(b, [midRow, keyRow]);
    shown[p.name] = s;
    const e = p.expected.error;
    // A coordinate is rounded to `decimals` digits: a distance moves by at most 2 sqrt(3) x half a digit.
    s.tolerance = 2 * Math.sqrt(3) * 0.5 * 10 ** -s.decimals * s.unit;
    check(e.interpolation === p.name && s.interpolation === p.name && s.attribute === p.name,
          `${p.name} report: the player names its interpolation (data: ${s.interpolation}, ` +
          `#player[data-interpolation]: ${s.attribute}, extract: ${e.interpolation})`);
    check(Math.abs(s.meanCm - e.position_mean_cm) <= s.tolerance && Math.abs(s.maxCm - e.position_max_cm) <= s.tolerance,
          `${p.name} report: the figure played measures mean ${s.meanCm.toFixed(4)} cm, max ${s.maxCm.toFixed(3)} cm ` +
          `from the original; extract --interp ${p.name} --json: ${e.position_mean_cm.toFixed(4)}, ` +
          `${e.position_max_cm.toFixed(3)} (tolerance ${s.tolerance.toFixed(3)} cm)`);
    const atKey = poseDistance(s.poses[keyRow].original, s.poses[keyRow].reconstructed);
    check(atKey <= Math.sqrt(3) * 10 ** -s.decimals, `${p.name} report: at key frame ${keys[gap]} the reconstruction ` +
          `is the original (${atKey.toFixed(4)} units apart)`);
    await b.evaluate((row) => window.keypose.player.seek(row), midRow);
    await setMode(b, 'reconstructed');
    await b.screenshotElement('#player-canvas', path.join(outDir, `player-${p.name}-between-keys.png`));
    await setMode(b, 'both');
    if (p.name === 'linear') {
      const none = await b.evaluate(() => ({ link: !!document.querySelector('#gltf-download'),
                                            note: document.querySelector('#gltf-none')?.textContent ?? '' }));
      check(!none.link && none.note.includes('no form for linear interpolation') && none.note.includes('choose slerp'),
            `linear report: no glTF link, and the page says why ("${none.note.slice(0, 60)}...")`);
      continue;
    }
    // The download link: its blob: URL read as the browser would save it.
    const link = await b.evaluate(async () => {
      const a = document.querySelector('#gltf-download');
      if (!a) return null;
      const bytes = new Uint8Array(await (await fetch(a.href)).arrayBuffer());
      let text = '';
      for (let i = 0; i < bytes.length; i += 0x8000) text += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
      return { href: a.href, name: a.getAttribute('download'), size: Number(a.dataset.bytes), base64: btoa(text) };
    });
    check(link !== null && link.href.startsWith('blob:') && link.name === `${path.parse(p.expected.file).name}.keys.cubic.glb`,
          `cubic report: a download link (${link ? `${link.name}, ${link.href.slice(0, 12)}...` : 'none'})`);
    if (!link) continue;
    const glb = Buffer.from(link.base64, 'base64');
    const written = fs.readFileSync(cubicGlbPath);
    const downloaded = path.join(outDir, link.name);
    fs.writeFileSync(downloaded, glb);
    check(glb.toString('latin1', 0, 4) === 'glTF' && glb.readUInt32LE(4) === 2 && glb.readUInt32LE(8) === glb.length &&
          glb.length === link.size, `cubic report: the link gives a glTF 2.0 binary of ${glb.length} bytes ` +
          `(magic "${glb.toString('latin1', 0, 4)}", version ${glb.readUInt32LE(4)}, length field ${glb.readUInt32LE(8)})`);
    check(glb.equals(written), `cubic report: the download is the .glb of extract --interp cubic --write-gltf ` +
          `(${written.length} bytes), byte for byte`);
    const v = validateGltf(downloaded, outDir);
    check(v.errors === 0 && v.warnings === 0, `cubic report: the Khronos glTF Validator finds ${v.errors} errors and ` +
          `${v.warnings} warnings in the download${v.messages.length ? ': ' + v.messages.join(' | ') : ''}`);
    if (b.download) {
      const saved = path.join(outDir, `clicked-${link.name}`);
      await b.download('#gltf-download', saved);
      const clicked = fs.readFileSync(saved);
      check(clicked.equals(written), `cubic report: clicking the link downloads the same ${clicked.length} bytes`);
    } else {
      console.log('note: this driver does not save downloads; the link was read with fetch() in the page');
    }
  }
  // Between keys the two players show two different poses, as far apart as keypose's
  // reconstructions are in their errors.
  const between = poseDistance(shown.linear.poses[midRow].reconstructed, shown.cubic.poses[midRow].reconstructed);
  const originals = poseDistance(shown.linear.poses[midRow].original, shown.cubic.poses[midRow].original);
  const apart = Math.abs(shown.linear.meanCm - shown.cubic.meanCm);
  const expectedApart = Math.abs(pages[0].expected.error.position_mean_cm - pages[1].expected.error.position_mean_cm);
  const tolerance = shown.linear.tolerance + shown.cubic.tolerance;
  check(originals <= 1e-9 && between * shown.cubic.unit > 10 * tolerance && Math.abs(apart - expectedApart) <= tolerance &&
        expectedApart > 2 * tolerance,
        `between keys (frame ${midRow + first}) the linear and cubic players show poses up to ` +
        `${(between * shown.cubic.unit).toFixed(2)} cm apart (originals ${originals} apart); their mean errors differ by ` +
        `${apart.toFixed(3)} cm, as extract's do (${expectedApart.toFixed(3)} cm; tolerance ${tolerance.toFixed(3)} cm)`);
  await b.goto(pathToFileURL(path.resolve(reportPath)).href);
  await b.waitFor('#player[data-ready="true"]', 20000);
}

// Clicks key i of a lane (selector of its markers) as a person would: the marker itself when it
// stands alone, else its numbered group and then the key in the list that opens.
async function clickKey(b, selector, i) {
  const info = await b.evaluate(([s, n]) => {
    const m = document.querySelectorAll(s)[n];
    return { group: m.getAttribute('data-group'), row: m.getAttribute('data-row'), hidden: m.hidden };
  }, [selector, i]);
  if (!info.group) {
    await b.clickNth(selector, i);
    return 'alone';
  }
  await b.clickNth(`.key-group[data-group="${info.group}"]`, 0);
  await b.clickNth(`#key-popup .key-choice[data-row="${info.row}"]`, 0);
  return 'grouped';
}

// A report with many keys (cmu/01_06.bvh, 5133 frames) made with --compare: every marker stays
// clickable (markers too close share a numbered group that lists them), no two buttons of a lane
// overlap, the compared method's keys are a lane of their own that a checkbox hides and shows.
async function denseChecks(b, check, { densePath, denseExtractPath, otherExtractPath, outDir }) {
  const expected = JSON.parse(fs.readFileSync(denseExtractPath, 'utf8'));
  const other = JSON.parse(fs.readFileSync(otherExtractPath, 'utf8'));
  await b.goto(pathToFileURL(path.resolve(densePath)).href);
  await b.waitFor('#player[data-ready="true"]', 30000);
  const frames = (selector) =>
    b.evaluate((s) => [...document.querySelectorAll(s)].map((e) => Number(e.dataset.frame)), selector);
  const keys = await frames('.key-marker');
  check(JSON.stringify(keys) === JSON.stringify(expected.keys),
        `dense: key markers (${keys.length}) equal the keys of extract --json (${expected.keys.length})`);
  const otherKeys = await frames('.compare-marker');
  check(JSON.stringify(otherKeys) === JSON.stringify(other.keys),
        `dense: the compared method's lane (${otherKeys.length}) equals its extract --json keys (${other.keys.length})`);
  // The buttons one can see in a lane never overlap and are wide enough to hit.
  const layout = await b.evaluate(() => [...document.querySelectorAll('.key-lane')].map((lane) => {
    const rects = [...lane.querySelectorAll('.key-marker, .compare-marker, .key-group')]
      .filter((e) => !e.hidden && e.offsetWidth > 0).map((e) => e.getBoundingClientRect())
      .sort((p, q) => p.left - q.left);
    let overlaps = 0, narrow = 0;
    for (let i = 0; i < rects.length; ++i) {
      if (rects[i].width < 7.5) ++narrow;
      if (i > 0 && rects[i].left < rects[i - 1].right - 0.5) ++overlaps;
    }
    return { method: lane.dataset.method, buttons: rects.length, overlaps, narrow,
             groups: lane.querySelectorAll('.key-group').length };
  }));
  check(layout.every((l) => l.overlaps === 0 && l.narrow === 0) && layout[0].groups > 0,
        `dense: lane buttons neither overlap nor are too narrow, close keys grouped (${JSON.stringify(layout)})`);
  // Clicking keys: grouped and alone, first, middle and last, and the compared lane.
  const grouped = await b.evaluate(() => [...document.querySelectorAll('.key-marker')]
    .map((m, i) => (m.hasAttribute('data-group') ? i : -1)).filter((i) => i >= 0));
  const alone = await b.evaluate(() => [...document.querySelectorAll('.key-marker')]
    .map((m, i) => (m.hasAttribute('data-group') ? -1 : i)).filter((i) => i >= 0));
  const picks = [...new Set([0, keys.length - 1, Math.floor(keys.length / 2), grouped[0], grouped[grouped.length - 1],
                             grouped[Math.floor(grouped.length / 2)], alone[Math.floor(alone.length / 2)]])]
    .filter((i) => i !== undefined && i >= 0 && i < keys.length);
  for (const i of picks) {
    const how = await clickKey(b, '.key-marker', i);
    const current = await b.evaluate(() => document.querySelector('#player').getAttribute('data-current-frame'));
    const popupHidden = await b.evaluate(() => document.querySelector('#key-popup').hidden);
    check(current === String(keys[i]) && popupHidden,
          `dense: click on key ${i} (${how}) shows frame ${keys[i]} (player: ${current}), list closed`);
  }
  for (const i of [...new Set([1, Math.floor(otherKeys.length / 2), otherKeys.length - 1])]) {
    const how = await clickKey(b, '.compare-marker', i);
    const current = await b.evaluate(() => document.querySelector('#player').getAttribute('data-current-frame'));
    check(current === String(otherKeys[i]), `dense: click on compared key ${i} (${how}) shows frame ${otherKeys[i]} ` +
          `(player: ${current})`);
  }
  // Next / previous key buttons step through the main keys.
  await b.evaluate(() => window.keypose.player.seek(0));
  await b.clickNth('#next-key', 0);
  await b.clickNth('#next-key', 0);
  const second = await b.evaluate(() => window.keypose.player.frame());
  await b.clickNth('#prev-key', 0);
  const first = await b.evaluate(() => window.keypose.player.frame());
  check(second === keys[2] && first === keys[1], `dense: next key twice shows ${second} (key 2 is ${keys[2]}), ` +
        `previous key ${first} (key 1 is ${keys[1]})`);
  await b.screenshotElement('#player', path.join(outDir, 'dense-player.png'));
  // The checkbox hides the compared lane and shows it again.
  const laneHeight = () => b.evaluate(() => document.querySelector('.compare-lane').offsetHeight);
  const shown = await laneHeight();
  await b.clickNth('.lane-toggle', 0);
  const hidden = await laneHeight();
  await b.clickNth('.lane-toggle', 0);
  const again = await laneHeight();
  check(shown > 0 && hidden === 0 && again === shown, `dense: the lane checkbox hides and shows the compared keys ` +
        `(${shown} -> ${hidden} -> ${again} px)`);
}

// A narrow strip (five poses): every text, as the browser lays it out in its own font, lies inside
// the picture.
async function narrowStripChecks(b, check, svgPath) {
  await b.goto(pathToFileURL(path.resolve(svgPath)).href);
  const boxes = await b.evaluate(() => {
    const svg = document.documentElement;
    const vb = svg.viewBox.baseVal;
    return { width: vb.width, height: vb.height,
             texts: [...document.querySelectorAll('text')].map((t) => {
               const r = t.getBBox();
               return { cls: t.getAttribute('class'), x: r.x, y: r.y, right: r.x + r.width, bottom: r.y + r.height };
             }) };
  });
  const outside = boxes.texts.filter((t) => t.x < 0 || t.y < 0 || t.right > boxes.width || t.bottom > boxes.height);
  const widest = Math.max(...boxes.texts.map((t) => t.right));
  check(boxes.texts.length > 10 && outside.length === 0,
        `narrow strip (${boxes.width} x ${boxes.height}): all ${boxes.texts.length} texts inside, rightmost ends at ` +
        `${widest.toFixed(1)}${outside.length ? '; outside: ' + JSON.stringify(outside) : ''}`);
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
