// Opens the player in Debian's Chromium (headless, through playwright-core), waits until it
// has loaded, optionally seeks, and saves a screenshot of the page.
// Usage: node web/tools/screenshot.mjs URL OUT.png [--size WxH] [--seek SECONDS]
// Prints the player's state as JSON on standard output. Exit status: 0 when the page is
// ready, 1 when it reports an error (its status line goes to standard error), 2 on a usage
// error or when Chromium cannot be started. CHROMIUM overrides /usr/bin/chromium.
import { launch } from './browser.mjs';

const args = process.argv.slice(2);
const positional = [];
let size = [512, 512];
let seekTo = null;
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--size') {
    size = args[++i]?.split('x').map(Number);
  } else if (args[i] === '--seek') {
    seekTo = Number(args[++i]);
  } else {
    positional.push(args[i]);
  }
}
if (positional.length !== 2 || size.length !== 2 || !size.every((n) => n > 0) || (seekTo !== null && !Number.isFinite(seekTo))) {
  console.error('usage: node screenshot.mjs URL OUT.png [--size WxH] [--seek SECONDS]');
  process.exit(2);
}
const [url, out] = positional;

let browser;
try {
  browser = await launch();
} catch (err) {
  console.error(`cannot start Chromium: ${err.message} (Debian package: chromium)`);
  process.exit(2);
}
let status = 0;
try {
  const page = await browser.newPage({ viewport: { width: size[0], height: size[1] } });
  const problems = [];
  page.on('pageerror', (err) => problems.push(`page error: ${err.message}`));
  page.on('console', (msg) => { if (msg.type() === 'error') problems.push(`console: ${msg.text()}`); });
  await page.goto(url);
  await page.waitForFunction(() => ['ready', 'empty', 'error'].includes(document.documentElement.dataset.state));
  const state = await page.evaluate(() => document.documentElement.dataset.state);
  if (state !== 'ready') {
    console.error(`the player is ${state}: ${await page.textContent('#status')}`);
    for (const p of problems) console.error(p);
    status = 1;
  } else {
    if (seekTo !== null) await page.evaluate((t) => window.fapPlayer.seek(t), seekTo);
    // Two animation frames: the seek is drawn and on screen.
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    await page.screenshot({ path: out });
    console.log(JSON.stringify(await page.evaluate(() => window.fapPlayer.state())));
    for (const p of problems) console.error(p);
  }
} finally {
  await browser.close();
}
process.exit(status);
