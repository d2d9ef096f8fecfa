// Browser check of the player's own controls, driven by crates/fap-tools/tests/cli/web.rs:
// opens URL (a page with nothing loaded), gives it GLB and WAV through its file input, plays,
// pauses and scrubs, checks that the animation keeps to the audio's clock, then drags the
// GLB onto the page and drops it (the drop zone shows, and the dropped file is opened) and
// drops a file it cannot play (it says so). Prints what it measured as JSON; exit 0 when every check holds, 1 when one
// fails, 2 on a usage error.
// With SHORT_WAV (sound shorter than the animation), also checks that the animation plays on
// to its end after the sound stops.
// With CLIP_S, also checks that the animation played is that many seconds long (a GLB with
// several animations plays the one named `fap`).
// Usage: node web/tests/player.mjs URL GLB WAV [SHORT_WAV [CLIP_S]]
import { readFileSync } from 'node:fs';
import { launch } from '../tools/browser.mjs';

const [url, glb, wav, shortWav, clipS] = process.argv.slice(2);
if (!url || !glb || !wav) {
  console.error('usage: node player.mjs URL GLB WAV [SHORT_WAV [CLIP_S]]');
  process.exit(2);
}
const browser = await launch();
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
  if (clipS) {
    check(Math.abs(seen.loaded.clip - Number(clipS)) < 1e-3, `the animation played lasts ${clipS} s`);
  }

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

  // The sound's clock, slowed to half speed from outside: the face follows the sound, not
  // the wall clock.
  seen.halfSpeed = await page.evaluate(async () => {
    const p = window.fapPlayer;
    p.seek(0);
    p.audio().playbackRate = 0.5;
    await p.play();
    const wall0 = performance.now();
    const t0 = p.state().time;
    await new Promise((r) => {
      const step = () => (performance.now() - wall0 >= 800 ? r() : requestAnimationFrame(step));
      requestAnimationFrame(step);
    });
    await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
    const s = p.state();
    p.pause();
    p.audio().playbackRate = 1;
    return { wall: (performance.now() - wall0) / 1000, advanced: s.drawnClock - t0, s };
  });
  check(seen.halfSpeed.advanced > 0.1 && seen.halfSpeed.advanced < 0.75 * seen.halfSpeed.wall,
    'at half the sound\'s speed the face moves at about half the wall clock\'s');
  check(Math.abs(seen.halfSpeed.s.animationTime - Math.min(seen.halfSpeed.s.drawnClock, seen.halfSpeed.s.clip)) < 1e-3,
    'the drawn animation is at the sound\'s time');

  // The drop zone: dragging files over the page shows it, and dropping them opens them (the
  // same GLB, under another name); a file that is neither a glTF nor a sound is said to be
  // nothing to play, and the face already open stays.
  const dragged = await page.evaluateHandle((b64) => {
    const raw = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const dt = new DataTransfer();
    dt.items.add(new File([raw], 'dropped.glb', { type: 'model/gltf-binary' }));
    return dt;
  }, readFileSync(glb).toString('base64'));
  await page.dispatchEvent('body', 'dragenter', { dataTransfer: dragged });
  seen.dragging = await page.evaluate(() => !document.getElementById('drop').hidden);
  check(seen.dragging, 'a drag over the page shows the drop zone');
  await page.dispatchEvent('body', 'drop', { dataTransfer: dragged });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('dropped.glb:')
    && document.documentElement.dataset.state === 'ready', null, { timeout: 20000 });
  seen.dropped = await page.evaluate(() => ({
    zoneHidden: document.getElementById('drop').hidden,
    status: document.getElementById('status').textContent,
    ...window.fapPlayer.state(),
  }));
  check(seen.dropped.zoneHidden, 'the drop zone hides once the files are dropped');
  check(Math.abs(seen.dropped.clip - seen.loaded.clip) < 1e-6 && seen.dropped.time === 0,
    'the dropped GLB is open, at its start');
  const junk = await page.evaluateHandle(() => {
    const dt = new DataTransfer();
    dt.items.add(new File(['not a face'], 'notes.txt', { type: 'text/plain' }));
    return dt;
  });
  await page.dispatchEvent('body', 'drop', { dataTransfer: junk });
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Nothing to play'),
    null, { timeout: 20000 });
  seen.junk = await page.evaluate(() => document.documentElement.dataset.state);
  check(seen.junk === 'ready', 'a file it cannot play leaves the open face as it was');

  if (shortWav) {
    // Sound shorter than the animation: the clock goes on from the sound's end to the
    // animation's, and stops there.
    await page.setInputFiles('#files', [glb, shortWav]);
    await page.waitForFunction(() => window.fapPlayer.state().audio > 0
      && window.fapPlayer.state().audio < window.fapPlayer.state().clip, null, { timeout: 20000 });
    await page.click('#play');
    await page.waitForFunction(() => {
      const s = window.fapPlayer.state();
      return !s.playing && s.time > s.audio;
    }, null, { timeout: 20000 });
    seen.short = await page.evaluate(() => window.fapPlayer.state());
    check(Math.abs(seen.short.time - seen.short.clip) < 1e-3, 'played on to the animation\'s end');
    check(Math.abs(seen.short.animationTime - seen.short.clip) < 1e-3, 'the face is at its last frame');
  }
} finally {
  await browser.close();
}
for (const v of Object.values(seen)) {
  for (const st of [v, v?.s]) if (st && Array.isArray(st.morphTargets)) st.morphTargets = st.morphTargets.length;
}
console.log(JSON.stringify(seen));
if (failures.length) console.error(failures.join('\n'));
process.exit(failures.length ? 1 : 0);
