// Times map.html in headless Chromium: seconds from navigation to the page's
// first picture (window.graspmap.rendered), and the page's own marks.
// Usage: NODE_PATH=build/third_party/playwright/node_modules node first_picture.js map.html [chromium]
'use strict';
const fs = require('fs');
const path = require('path');
const { launch } = require('./chromium');

(async () => {
  const html = process.argv[2];
  const browser = await launch(process.argv[3] || '/usr/bin/chromium');
  try {
    const errors = [];
    browser.page.on('pageerror', (e) => errors.push(String(e)));
    const t0 = Date.now();
    await browser.page.goto('file://' + path.resolve(html), {timeout: 0});
    await browser.page.waitForFunction(() => window.graspmap && window.graspmap.rendered, null, {timeout: 0, polling: 100});
    const seconds = (Date.now() - t0) / 1000;
    const marks = await browser.page.evaluate(() => ({decoded_ms: window.graspmap.decodedMs,
                                                      first_picture_ms: window.graspmap.firstPictureMs,
                                                      level: window.graspmap.level ? window.graspmap.level() : null}));
    console.log(JSON.stringify({file: html, bytes: fs.statSync(html).size, first_picture_s: seconds, ...marks, errors}));
  } finally {
    await browser.close();
  }
})().catch((e) => { console.error(e.stack || String(e)); process.exit(1); });
