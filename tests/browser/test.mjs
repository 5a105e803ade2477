// Opens a keypose HTML report in Debian's headless chromium (driven by playwright-core) and checks
// what a user would see: no console error, no network request, key markers equal to the keys of
// `keypose extract --json`, clicking a marker moves the player there, playing advances frames,
// and the screenshots are not blank.
//
// usage: node test.mjs REPORT.html EXTRACT.json OUT_DIR
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import zlib from 'node:zlib';
import { pathToFileURL } from 'node:url';

const [reportPath, extractPath, outDir] = process.argv.slice(2);
if (!reportPath || !extractPath || !outDir) {
  console.error('usage: node test.mjs REPORT.html EXTRACT.json OUT_DIR');
  process.exit(2);
}
const expected = JSON.parse(fs.readFileSync(extractPath, 'utf8'));
const failures = [];
function check(ok, what) {
  if (ok) {
    console.log(`ok: ${what}`);
  } else {
    console.log(`FAIL: ${what}`);
    failures.push(what);
  }
}

// Minimal PNG decoder (8-bit RGB/RGBA, as chromium writes screenshots): returns {width, height,
// channels, pixels}.
function decodePng(buf) {
  const sig = Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
  if (!buf.subarray(0, 8).equals(sig)) throw new Error('not a PNG');
  let off = 8, width = 0, height = 0, depth = 0, type = 0;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off);
    const kind = buf.toString('latin1', off + 4, off + 8);
    const data = buf.subarray(off + 8, off + 8 + len);
    if (kind === 'IHDR') {
      width = data.readUInt32BE(0); height = data.readUInt32BE(4); depth = data[8]; type = data[9];
    } else if (kind === 'IDAT') {
      idat.push(data);
    }
    off += 12 + len;
  }
  if (depth !== 8 || (type !== 2 && type !== 6)) throw new Error(`unsupported PNG depth ${depth} type ${type}`);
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
function pixelStats(png) {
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

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'keypose-chromium-'));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  viewport: { width: 1200, height: 900 },
});
try {
  const page = context.pages()[0] || await context.newPage();
  const consoleErrors = [];
  const foreignRequests = [];
  page.on('console', (msg) => { if (msg.type() === 'error') consoleErrors.push(msg.text()); });
  page.on('pageerror', (err) => consoleErrors.push(String(err)));
  page.on('request', (req) => {
    const url = req.url();
    if (!url.startsWith('file:') && !url.startsWith('data:')) foreignRequests.push(url);
  });

  await page.goto(pathToFileURL(path.resolve(reportPath)).href, { waitUntil: 'load' });
  await page.waitForSelector('#player[data-ready="true"]', { timeout: 20000 });

  const markerFrames = await page.$$eval('.key-marker', (els) => els.map((e) => Number(e.dataset.frame)));
  check(JSON.stringify(markerFrames) === JSON.stringify(expected.keys),
        `key markers (${markerFrames.length}) equal the keys of extract --json (${expected.keys.length})`);
  const resultKeys = await page.evaluate(() => window.keypose.result.keys);
  check(JSON.stringify(resultKeys) === JSON.stringify(expected.keys), 'window.keypose.result.keys equal extract keys');
  const stripFrames = await page.$$eval('#keys .pose', (els) => els.map((e) => Number(e.dataset.frame)));
  check(JSON.stringify(stripFrames) === JSON.stringify(expected.keys), 'one strip pose per key, same frames');
  check(await page.getAttribute('#player', 'data-current-frame') === String(expected.keys[0]),
        'player starts at the first key');

  // Clicking a marker moves the player to that frame (several markers, last one included).
  const picks = [...new Set([1, Math.floor(markerFrames.length / 2), markerFrames.length - 1, 0])]
    .filter((i) => i >= 0 && i < markerFrames.length);
  for (const i of picks) {
    await page.locator('.key-marker').nth(i).click();
    const current = await page.getAttribute('#player', 'data-current-frame');
    const label = await page.textContent('#frame-label');
    check(current === String(markerFrames[i]) && label.startsWith(`frame ${markerFrames[i]} `),
          `click on marker ${i} shows frame ${markerFrames[i]} (player: ${current}, label: "${label}")`);
  }

  // Scrubbing: the range input moves the player.
  const target = Math.min(10, expected.frames - 1);
  await page.$eval('#scrub', (el, v) => { el.value = String(v); el.dispatchEvent(new Event('input')); }, target);
  const scrubbed = Number(await page.getAttribute('#player', 'data-current-row'));
  check(scrubbed === target, `scrubbing to row ${target} shows row ${scrubbed}`);

  // Play advances, pause stops.
  await page.evaluate(() => window.keypose.player.seek(0));
  await page.click('#play');
  await page.waitForTimeout(600);
  await page.click('#play');
  const played = Number(await page.getAttribute('#player', 'data-current-row'));
  check(played > 0 && (await page.getAttribute('#player', 'data-playing')) === 'false',
        `play advanced to row ${played} and pause stopped`);

  // A key frame in "both" mode, then screenshots that must not be blank.
  await page.locator('.key-marker').nth(Math.floor(markerFrames.length / 2)).click();
  await page.evaluate(() => window.keypose.player.seek(Math.floor(window.keypose.data.frames / 2) + 3));
  fs.mkdirSync(outDir, { recursive: true });
  const canvasShot = await page.locator('#player-canvas').screenshot({ path: path.join(outDir, 'player.png') });
  const cs = pixelStats(decodePng(canvasShot));
  check(cs.colours >= 8 && cs.inkShare > 0.005,
        `player screenshot is not blank (${cs.colours} colours, ${(100 * cs.inkShare).toFixed(2)} % ink)`);
  const stripShot = await page.locator('#keys .figure').screenshot({ path: path.join(outDir, 'strip.png') });
  const ss = pixelStats(decodePng(stripShot));
  check(ss.colours >= 8 && ss.inkShare > 0.005,
        `key strip screenshot is not blank (${ss.colours} colours, ${(100 * ss.inkShare).toFixed(2)} % ink)`);
  await page.screenshot({ path: path.join(outDir, 'page.png'), fullPage: true });

  check(consoleErrors.length === 0, `no console error${consoleErrors.length ? ': ' + consoleErrors.join(' | ') : ''}`);
  check(foreignRequests.length === 0, `no network request${foreignRequests.length ? ': ' + foreignRequests.join(' ') : ''}`);
} finally {
  await context.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
if (failures.length) {
  console.log(`browser test: ${failures.length} failure(s)`);
  process.exit(1);
}
console.log('browser test: all checks passed');
