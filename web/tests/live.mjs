// Browser check of the player's live mode, driven by crates/fap-tools/tests/cli/web.rs:
// opens URL (a fap-serve --live page), prints "open" once its WebSocket is connected, then
// waits until the avatar shows the weights given as JSON in EXPECT (within 1e-3), and prints
// the weights it saw. Exit status 0 on a match, 1 on a timeout, 2 on a usage error.
// Usage: node web/tests/live.mjs URL EXPECT_JSON
import { launch } from '../tools/browser.mjs';

const [url, expectJson] = process.argv.slice(2);
if (!url || !expectJson) {
  console.error('usage: node live.mjs URL EXPECT_JSON');
  process.exit(2);
}
const expected = JSON.parse(expectJson);
const browser = await launch();
let status = 0;
try {
  const page = await browser.newPage({ viewport: { width: 320, height: 320 } });
  page.on('pageerror', (err) => console.error(`page error: ${err.message}`));
  await page.goto(url);
  await page.waitForFunction(() => document.documentElement.dataset.live === 'open', null, { timeout: 20000 });
  console.log('open');
  try {
    await page.waitForFunction((want) => {
      const got = window.fapPlayer.weights();
      return Object.entries(want).every(([k, v]) => Math.abs((got[k] ?? NaN) - v) < 1e-3);
    }, expected, { timeout: 20000 });
  } catch {
    status = 1;
  }
  const seen = await page.evaluate(() => window.fapPlayer.weights());
  console.log(JSON.stringify(Object.fromEntries(Object.keys(expected).map((k) => [k, seen[k] ?? null]))));
  if (status) console.error('the page did not show the expected weights in 20 s');
} finally {
  await browser.close();
}
process.exit(status);
