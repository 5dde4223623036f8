// Drives map.html in headless Chromium through playwright-core (see test_viewer.sh).
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const { chromium } = require('playwright-core');

const [html, ply, graspsJson, shot] = process.argv.slice(2);
function fail(msg) { console.error('FAIL: ' + msg); process.exit(1); }

// Expected numbers, from the other outputs of the same run.
const header = fs.readFileSync(ply).subarray(0, 4096).toString('latin1');
const m = /element vertex (\d+)/.exec(header);
if (!m) fail('no vertex count in ' + ply);
const voxels = Number(m[1]);
const graspList = JSON.parse(fs.readFileSync(graspsJson, 'utf8')).grasps;
const grasps = graspList.length;
const rolls = Number(/comment graspmap rolls=(\d+)/.exec(header)[1]);

(async () => {
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'graspmap-chromium-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.CHROMIUM,
    headless: true,
    viewport: {width: 1280, height: 800},
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const errors = [], requests = [];
  try {
    const page = context.pages()[0] || await context.newPage();
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('request', (r) => { if (!r.url().startsWith('file:') && !r.url().startsWith('data:')) requests.push(r.url()); });
    await page.goto('file://' + path.resolve(html));
    try {
      await page.waitForFunction(() => window.graspmap && window.graspmap.rendered, null, {timeout: 90000});
    } catch (e) {
      fail('the page did not render: ' + (errors.join('; ') || e.message));
    }
    const got = await page.evaluate(() => ({
      voxels: window.graspmap.voxels, grasps: window.graspmap.grasps,
      voxelsText: document.getElementById('gm-voxels').textContent,
      graspsText: document.getElementById('gm-grasps').textContent,
      rows: document.querySelectorAll('#grasps tbody tr').length,
      visible: document.getElementById('gm-visible').textContent,
      webgl: !!document.querySelector('#view canvas').getContext('webgl2'),
    }));
    if (got.voxels !== voxels || Number(got.voxelsText) !== voxels) fail(`voxels: page ${got.voxels}/${got.voxelsText}, map.ply ${voxels}`);
    if (got.grasps !== grasps || Number(got.graspsText) !== grasps || got.rows !== grasps)
      fail(`grasps: page ${got.grasps}/${got.graspsText}/${got.rows} rows, grasps.json ${grasps}`);
    if (Number(got.visible) !== voxels) fail(`threshold 0 shows ${got.visible} of ${voxels} voxels`);
    // The threshold slider hides voxels below it; a pick lists every roll.
    const shownAtHalf = await page.evaluate(() => {
      const s = document.getElementById('threshold');
      s.value = '0.5';
      s.dispatchEvent(new Event('input'));
      return Number(document.getElementById('gm-visible').textContent);
    });
    if (!(shownAtHalf < voxels)) fail(`threshold 0.5 still shows ${shownAtHalf} of ${voxels} voxels`);
    await page.evaluate(() => { const s = document.getElementById('threshold'); s.value = '0'; s.dispatchEvent(new Event('input')); });
    await page.click('#grasps tbody tr');
    const pickedRows = await page.evaluate(() => document.querySelectorAll('#picked tbody tr').length);
    if (pickedRows !== rolls) fail(`a picked voxel lists ${pickedRows} rolls, expected ${rolls}`);
    // The clicked grasp's probe terms: those of grasps.json, no other.
    const termsText = await page.evaluate(() => document.getElementById('grasp-terms').textContent);
    const want = graspList.length ? graspList[0].terms : {};
    for (const [k, v] of Object.entries(want))
      if (!termsText.includes(k + ' ' + v)) fail(`the grasp's terms show "${termsText}", grasps.json has ${k} ${v}`);
    if (Object.keys(want).length === 8 && termsText.includes('not computed')) fail(`all terms computed, yet: ${termsText}`);
    // plan --calibration: p_success on the picked voxel and the grasp, and a
    // colouring by it; neither without.
    const calibrated = graspList.length > 0 && 'p_success' in graspList[0];
    const cal = await page.evaluate(() => {
      const row = document.getElementById('colour-by-row');
      const out = {flag: window.graspmap.calibrated, shown: !row.hidden,
                   picked: document.getElementById('picked').textContent,
                   terms: document.getElementById('grasp-terms').textContent};
      if (out.shown) {
        const s = document.getElementById('colour-by');
        s.value = 'p_success';
        s.dispatchEvent(new Event('change'));
        out.label = document.getElementById('colour-label').textContent;
      }
      return out;
    });
    if (cal.flag !== calibrated || cal.shown !== calibrated) fail(`calibrated ${calibrated}, the page says ${cal.flag}/${cal.shown}`);
    if (calibrated && !(cal.picked.includes('p_success') && cal.terms.includes('p_success') && cal.label.includes('p_success')))
      fail(`a calibrated page shows no p_success: "${cal.picked}" / "${cal.terms}" / "${cal.label}"`);
    if (!calibrated && cal.picked.includes('p_success')) fail(`an uncalibrated page shows p_success: "${cal.picked}"`);
    // Back to the whole view, then a screenshot that must not be blank.
    await page.reload();
    await page.waitForFunction(() => window.graspmap && window.graspmap.rendered, null, {timeout: 90000});
    const png = await page.screenshot({path: shot});
    const stats = await page.evaluate(async (b64) => {
      const img = new Image();
      img.src = 'data:image/png;base64,' + b64;
      await img.decode();
      const c = document.createElement('canvas');
      c.width = img.width; c.height = img.height;
      const g = c.getContext('2d');
      g.drawImage(img, 0, 0);
      const view = document.getElementById('view').getBoundingClientRect();
      const d = g.getImageData(0, 0, Math.floor(view.width), img.height).data;
      let fg = 0; const colours = new Set();
      for (let i = 0; i < d.length; i += 4) {
        if (Math.abs(d[i] - 250) + Math.abs(d[i + 1] - 250) + Math.abs(d[i + 2] - 250) > 30) ++fg;
        colours.add((d[i] >> 3) << 10 | (d[i + 1] >> 3) << 5 | (d[i + 2] >> 3));
      }
      return {fg: fg / (d.length / 4), colours: colours.size};
    }, png.toString('base64'));
    if (!(stats.fg > 0.02 && stats.colours > 20))
      fail(`the screenshot looks blank: ${(100 * stats.fg).toFixed(2)}% foreground, ${stats.colours} colours`);
    if (requests.length) fail('the page fetched ' + requests.join(', '));
    if (errors.length) fail('page errors: ' + errors.join('; '));
    console.log(`viewer: ${voxels} voxels, ${grasps} grasps, ${shownAtHalf} at >= 0.5, webgl2 ${got.webgl}, ` +
                `${(100 * stats.fg).toFixed(1)}% of the view drawn in ${stats.colours} colours; screenshot ${shot}`);
  } finally {
    await context.close();
    fs.rmSync(userDataDir, {recursive: true, force: true});
  }
})().catch((e) => fail(e.stack || String(e)));
