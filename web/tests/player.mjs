// Browser check of the player's own controls, driven by crates/fap-tools/tests/cli/web.rs:
// opens URL (a page with nothing loaded), gives it GLB and WAV through its file input (the
// drop zone's path), plays, pauses and scrubs, and checks that the animation keeps to the
// audio's clock. Prints what it measured as JSON; exit 0 when every check holds, 1 when one
// fails, 2 on a usage error.
// Usage: node web/tests/player.mjs URL GLB WAV
import { chromium } from 'playwright-core';

const [url, glb, wav] = process.argv.slice(2);
if (!url || !glb || !wav) {
  console.error('usage: node player.mjs URL GLB WAV');
  process.exit(2);
}
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--no-first-run', '--disable-quic', '--autoplay-policy=no-user-gesture-required'],
});
const failures = [];
const check = (ok, what) => { if (!ok) failures.push(what); };
const seen = {};
try {
  const page = await browser.newPage({ viewport: { width: 480, height: 480 } });
  page.on('pageerror', (err) => failures.push(`page error: ${err.message}`));
  await page.goto(url);
  await page.waitForFunction(() => ['ready', 'empty', 'error'].includes(document.documentElement.dataset.state));
  seen.before = await page.evaluate(() => document.documentElement.dataset.state);
  check(seen.before === 'empty', 'the page starts with nothing loaded');

  await page.setInputFiles('#files', [glb, wav]);
  await page.waitForFunction(() => {
    const s = window.fapPlayer.state();
    return document.documentElement.dataset.state === 'ready' && s.audio > 0 && s.animations === 1;
  }, null, { timeout: 20000 });
  seen.loaded = await page.evaluate(() => window.fapPlayer.state());

  await page.click('#play');
  await page.waitForFunction(() => window.fapPlayer.state().time > 0.5, null, { timeout: 20000 });
  // Two frames drawn while playing: the animation shows the audio's time.
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  seen.playing = await page.evaluate(() => window.fapPlayer.state());
  check(seen.playing.playing, 'playing after the play button');
  // (The animation holds its last frame once the clock passes its end.)
  check(Math.abs(seen.playing.animationTime - Math.min(seen.playing.drawnClock, seen.playing.clip)) < 1e-3,
    'the drawn animation is at the clock\'s time');
  check(Math.abs(seen.playing.drawnAudio - seen.playing.drawnClock) < 0.02,
    'the clock is the audio\'s');

  await page.click('#play');
  const paused = await page.evaluate(() => window.fapPlayer.state().time);
  // Ten frames later the paused clock has not moved.
  await page.evaluate(() => new Promise((r) => {
    let n = 0;
    const step = () => (++n >= 10 ? r() : requestAnimationFrame(step));
    requestAnimationFrame(step);
  }));
  seen.paused = await page.evaluate(() => window.fapPlayer.state());
  check(!seen.paused.playing && Math.abs(seen.paused.time - paused) < 1e-6, 'pause holds the clock');

  await page.evaluate(() => {
    const scrub = document.getElementById('scrub');
    scrub.value = '0.25';
    scrub.dispatchEvent(new Event('input'));
  });
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  seen.scrubbed = await page.evaluate(() => window.fapPlayer.state());
  check(Math.abs(seen.scrubbed.time - 0.25) < 1e-3, 'the slider sets the clock');
  check(Math.abs(seen.scrubbed.animationTime - 0.25) < 1e-3, 'the slider moves the animation');
  check(Math.abs(seen.scrubbed.drawnAudio - 0.25) < 0.05, 'the slider moves the audio');
} finally {
  await browser.close();
}
for (const k of Object.keys(seen)) if (seen[k] && seen[k].morphTargets) seen[k].morphTargets = seen[k].morphTargets.length;
console.log(JSON.stringify(seen));
if (failures.length) console.error(failures.join('\n'));
process.exit(failures.length ? 1 : 0);
