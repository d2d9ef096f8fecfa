// Starts Debian's Chromium headless through playwright-core, with the flags a closed,
// GPU-less machine needs (software WebGL, no background networking) and sound that plays
// without a click. CHROMIUM overrides /usr/bin/chromium.
import { chromium } from 'playwright-core';

export function launch() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--no-first-run', '--disable-quic', '--autoplay-policy=no-user-gesture-required'],
  });
}
