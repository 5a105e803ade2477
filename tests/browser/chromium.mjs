// Opens a keypose HTML report in Debian's headless chromium (driven by playwright-core over the
// DevTools protocol) and runs the shared checks of checks.mjs on it.
//
// usage: node chromium.mjs REPORT.html EXTRACT.json OUT_DIR CUBIC.html CUBIC.json CUBIC.glb [DENSE...]
// (env CHROMIUM: the binary; see checks.mjs parseArgs)
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { parseArgs, runInBrowser } from './checks.mjs';

const args = parseArgs('chromium.mjs');
const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';
const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'keypose-chromium-'));
const launchStart = Date.now();
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath,
  headless: true,
  timeout: 90000,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  viewport: { width: 1200, height: 900 },
});
await runInBrowser({
  open: async () => {
    const page = context.pages()[0] || await context.newPage();
    return {
      page,
      name: `${execFileSync(executablePath, ['--version'], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'ignore'] }).trim()} (playwright-core, DevTools protocol)`,
      clickNth: (selector, i) => page.locator(selector).nth(i).click(),
      screenshotElement: (selector, file) => page.locator(selector).screenshot({ path: file }),
      screenshotPage: (file) => page.screenshot({ path: file, fullPage: true }),
      download: async (selector, file) => {
        const [download] = await Promise.all([page.waitForEvent('download'), page.locator(selector).click()]);
        await download.saveAs(file);
      },
    };
  },
  close: () => context.close(),
  userDataDir,
  launchStart,
}, args);
