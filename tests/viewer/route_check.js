// Drives route.html (graspmap route) in headless Chromium (see test_viewer.sh):
// the route's grasps as numbered markers (1: the start) and the line that
// joins them, against route.json; the map under them against the plan's map.ply.
'use strict';
const fs = require('fs');
const path = require('path');
const { launch } = require('./chromium');

const [html, routeJson, ply] = process.argv.slice(2);
function fail(msg) { console.error('FAIL: ' + msg); process.exit(1); }

const route = JSON.parse(fs.readFileSync(routeJson, 'utf8'));
const vertices = Number(/element vertex (\d+)/.exec(fs.readFileSync(ply).subarray(0, 4096).toString('latin1'))[1]);

(async () => {
  const browser = await launch(process.env.CHROMIUM);
  const errors = [];
  try {
    const page = browser.page;
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.goto('file://' + path.resolve(html));
    try {
      await page.waitForFunction(() => window.graspmap && window.graspmap.rendered, null, {timeout: 90000});
    } catch (e) {
      fail('the page did not render: ' + (errors.join('; ') || e.message));
    }
    const got = await page.evaluate(() => ({voxels: window.graspmap.voxels, line: window.graspmap.route(),
                                            marks: window.graspmap.markers(), layers: window.graspmap.layers(),
                                            rows: document.querySelectorAll('#grasps tbody tr').length}));
    if (got.voxels !== vertices) fail(`route.html shows ${got.voxels} voxels, the map.ply ${vertices}`);
    const steps = route.grasps;
    if (!got.line || got.line.length !== steps.length) fail(`the route's line has ${got.line && got.line.length} points, route.json ${steps.length} grasps`);
    steps.forEach((g, s) => {
      if (got.line[s].join() !== g.position.join()) fail(`step ${s}: line at (${got.line[s]}), route.json (${g.position})`);
      const m = got.marks[s];
      if (!m || m.rank !== s + 1 || m.text !== String(s + 1)) fail(`step ${s}: marker ${JSON.stringify(m)}`);
    });
    if (got.marks.length !== steps.length || got.rows !== steps.length) fail(`${got.marks.length} markers, ${got.rows} rows, ${steps.length} steps`);
    if (!got.layers.includes('show-route')) fail('no route layer: ' + got.layers);
    if (errors.length) fail('page errors: ' + errors.join('; '));
    console.log(`route viewer: ${steps.length} grasps (${route.steps} steps) as numbered markers on a line, as route.json has them, ` +
                `over ${got.voxels} map voxels`);
  } finally {
    await browser.close();
  }
})().catch((e) => fail(e.stack || String(e)));
