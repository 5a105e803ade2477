// Opens a keypose HTML report in Debian's headless firefox-esr (driven by puppeteer-core over
// WebDriver BiDi, which stock Firefox speaks natively, so no patched browser is downloaded) and
// runs the shared checks of checks.mjs on it.
//
// usage: node firefox.mjs REPORT.html EXTRACT.json OUT_DIR   (env FIREFOX: the binary)
import puppeteer from 'puppeteer-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { parseArgs, runChecks, finish } from './checks.mjs';

const args = parseArgs('firefox.mjs');
// A fresh profile each run; puppeteer-core writes its automation prefs (no updates, no
// telemetry, no safe browsing, ...) into it. Startup in a container can take several seconds:
// generous launch and protocol timeouts.
const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'keypose-firefox-'));
const launchStart = Date.now();
const browser = await puppeteer.launch({
  browser: 'firefox',
  executablePath: process.env.FIREFOX || '/usr/bin/firefox-esr',
  headless: true,
  userDataDir,
  timeout: 90000,
  protocolTimeout: 90000,
  defaultViewport: { width: 1200, height: 900 },
  extraPrefsFirefox: {
    // Background fetches a test profile does not need (remote settings, experiments, captive
    // portal and connectivity probes).
    'messaging-system.rsexperimentloader.enabled': false,
    'app.shield.optoutstudies.enabled': false,
    'network.captive-portal-service.enabled': false,
    'network.connectivity-service.enabled': false,
    'services.settings.server': 'data:,',
  },
});
let failures;
try {
  const page = await browser.newPage();
  const adapter = {
    name: `${await browser.version()} (puppeteer-core, WebDriver BiDi)`,
    consoleErrors: [],
    pageErrors: [],
    requests: [],
    goto: (url) => page.goto(url, { waitUntil: 'load' }),
    waitFor: (selector, timeout) => page.waitForSelector(selector, { timeout }),
    evaluate: (fn, arg) => page.evaluate(fn, arg),
    clickNth: async (selector, i) => {
      const handles = await page.$$(selector);
      if (i >= handles.length) throw new Error(`${selector}: no match number ${i}`);
      await handles[i].click();
    },
    screenshotElement: async (selector, file) => {
      const handle = await page.$(selector);
      if (!handle) throw new Error(`${selector}: no match`);
      return Buffer.from(await handle.screenshot({ path: file }));
    },
    screenshotPage: async (file) => Buffer.from(await page.screenshot({ path: file, fullPage: true })),
  };
  page.on('console', (msg) => { if (msg.type() === 'error') adapter.consoleErrors.push(msg.text()); });
  page.on('pageerror', (err) => adapter.pageErrors.push(String(err)));
  page.on('request', (req) => adapter.requests.push(req.url()));
  const checksStart = Date.now();
  console.log(`launch: ${checksStart - launchStart} ms`);
  failures = await runChecks(adapter, args);
  console.log(`checks: ${Date.now() - checksStart} ms`);
} finally {
  await browser.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
finish(failures);
