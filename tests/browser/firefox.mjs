// Opens a keypose HTML report in Debian's headless firefox-esr (driven by puppeteer-core over
// WebDriver BiDi, which stock Firefox speaks natively, so no patched browser is downloaded) and
// runs the shared checks of checks.mjs on it.
//
// usage: node firefox.mjs REPORT.html EXTRACT.json OUT_DIR CUBIC.html CUBIC.json CUBIC.glb [DENSE...]
// (env FIREFOX: the binary; see checks.mjs parseArgs)
import puppeteer from 'puppeteer-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { parseArgs, runInBrowser } from './checks.mjs';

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
await runInBrowser({
  open: async () => {
    const page = await browser.newPage();
    return {
      page,
      name: `${await browser.version()} (puppeteer-core, WebDriver BiDi)`,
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
  },
  close: () => browser.close(),
  userDataDir,
  launchStart,
}, args);
