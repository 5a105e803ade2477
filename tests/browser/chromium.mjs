// Opens a keypose HTML report in Debian's headless chromium (driven by playwright-core over the
// DevTools protocol) and runs the shared checks of checks.mjs on it.
//
// usage: node chromium.mjs REPORT.html EXTRACT.json OUT_DIR   (env CHROMIUM: the binary)
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { parseArgs, runChecks, finish } from './checks.mjs';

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
let failures;
try {
  const page = context.pages()[0] || await context.newPage();
  const adapter = {
    name: `${execFileSync(executablePath, ['--version'], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'ignore'] }).trim()} (playwright-core, DevTools protocol)`,
    consoleErrors: [],
    pageErrors: [],
    requests: [],
    goto: (url) => page.goto(url, { waitUntil: 'load' }),
    waitFor: (selector, timeout) => page.waitForSelector(selector, { timeout }),
    evaluate: (fn, arg) => page.evaluate(fn, arg),
    clickNth: (selector, i) => page.locator(selector).nth(i).click(),
    screenshotElement: (selector, file) => page.locator(selector).screenshot({ path: file }),
    screenshotPage: (file) => page.screenshot({ path: file, fullPage: true }),
  };
  page.on('console', (msg) => { if (msg.type() === 'error') adapter.consoleErrors.push(msg.text()); });
  page.on('pageerror', (err) => adapter.pageErrors.push(String(err)));
  page.on('request', (req) => adapter.requests.push(req.url()));
  const checksStart = Date.now();
  console.log(`launch: ${checksStart - launchStart} ms`);
  failures = await runChecks(adapter, args);
  console.log(`checks: ${Date.now() - checksStart} ms`);
} finally {
  await context.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
finish(failures);
