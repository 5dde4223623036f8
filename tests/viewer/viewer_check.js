// Drives map.html in headless Chromium through playwright-core (see test_viewer.sh):
// the page's decoded buffers against map.ply, the markers, the controls, a screenshot.
'use strict';
const fs = require('fs');
const path = require('path');
const { launch } = require('./chromium');

const [html, ply, graspsJson, shot] = process.argv.slice(2);
function fail(msg) { console.error('FAIL: ' + msg); process.exit(1); }

// Expected numbers, from the other outputs of the same run.
const header = fs.readFileSync(ply).subarray(0, 4096).toString('latin1');
const m = /element vertex (\d+)/.exec(header);
if (!m) fail('no vertex count in ' + ply);
const vertices = Number(m[1]);
const graspsDoc = JSON.parse(fs.readFileSync(graspsJson, 'utf8'));
const graspList = graspsDoc.grasps;
const grasps = graspList.length;
const rolls = Number(/comment graspmap rolls=(\d+)/.exec(header)[1]);
const leaf = Number(/comment graspmap resolution=([^\s]+)/.exec(header)[1]);

// map.ply's vertices, read from its header's description (binary little endian).
function readPly(file) {
  const b = fs.readFileSync(file), end = b.indexOf('end_header\n') + 11;
  const sizes = {float: 4, double: 8, uchar: 1, ushort: 2, int: 4, uint: 4};
  const props = [];
  let stride = 0;
  for (const line of b.subarray(0, end).toString('latin1').split('\n')) {
    const p = /^property (\w+) (\w+)$/.exec(line);
    if (p) { props.push({type: p[1], name: p[2], at: stride}); stride += sizes[p[1]]; }
  }
  const read = {float: (o) => b.readFloatLE(o), double: (o) => b.readDoubleLE(o), uchar: (o) => b.readUInt8(o),
                ushort: (o) => b.readUInt16LE(o), int: (o) => b.readInt32LE(o), uint: (o) => b.readUInt32LE(o)};
  return (n) => Object.fromEntries(props.map((p) => [p.name, read[p.type](end + n * stride + p.at)]));
}
const plyVertex = readPly(ply);
// The page's map voxels are map.ply's scored vertices; the filtered ones
// (plan --approach-cone, --reach) are a layer of their own.
const hasFiltered = /property uchar filtered\n/.test(header), scoredVertex = [], filteredVertex = [];
for (let n = 0; n < vertices; ++n) (hasFiltered && plyVertex(n).filtered ? filteredVertex : scoredVertex).push(n);
const voxels = scoredVertex.length;
const vertex = (n) => plyVertex(scoredVertex[n]);
const hasCorridor = /property uchar corridor_r0\n/.test(header);

(async () => {
  const browser = await launch(process.env.CHROMIUM);
  const errors = [], requests = [];
  try {
    const page = browser.page;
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
    // The decoded buffers against map.ply: voxel indices exactly, scores as
    // float32, best roll, every roll's score, at about 1500 voxels spread
    // over the map.
    const samples = new Set([0, voxels - 1]);
    for (let n = 0; n < voxels; n += Math.max(1, Math.floor(voxels / 1500))) samples.add(n);
    const decoded = await page.evaluate((ns) => ns.map((n) => window.graspmap.voxel(n)), [...samples]);
    let scoredSamples = 0, fragileSamples = 0, corridorSamples = 0;
    [...samples].forEach((n, q) => {
      const want = vertex(n), got = decoded[q];
      const ijk = ['x', 'y', 'z'].map((a) => Math.round(want[a] / leaf - 0.5));
      if (got.ijk.join() !== ijk.join()) fail(`voxel ${n}: page (${got.ijk}), map.ply (${ijk})`);
      if (got.value !== Math.fround(want.score) || got.best_roll !== want.best_roll)
        fail(`voxel ${n}: page score ${got.value} roll ${got.best_roll}, map.ply ${want.score} roll ${want.best_roll}`);
      for (let r = 0; r < rolls; ++r)
        if (got.rolls[r] !== Math.fround(want['score_r' + r])) fail(`voxel ${n} roll ${r}: ${got.rolls[r]} vs ${want['score_r' + r]}`);
      if ('p_success' in want && got.p_success !== Math.fround(want.p_success)) fail(`voxel ${n}: p_success ${got.p_success}`);
      if (got.fragile !== (want.fragile === 1)) fail(`voxel ${n}: page fragile ${got.fragile}, map.ply ${want.fragile}`);
      // plan --approach-clearance: each roll's corridor flag, none without.
      if (hasCorridor !== (got.corridor !== null)) fail(`voxel ${n}: corridor flags ${got.corridor}, map.ply has ${hasCorridor}`);
      for (let r = 0; hasCorridor && r < rolls; ++r)
        if (got.corridor[r] !== (want['corridor_r' + r] === 1)) fail(`voxel ${n} roll ${r}: corridor ${got.corridor[r]}`);
      if (hasCorridor) corridorSamples += got.corridor.some((f) => f);
      fragileSamples += got.fragile;
      scoredSamples += want.score > 0;
    });
    const layers = await page.evaluate(() => window.graspmap.layers());
    // The corridor layer recolours the failed voxels (every roll failed:
    // red, some: orange) and gives back the score colours when off.
    if (hasCorridor !== layers.includes('show-corridor')) fail(`corridor layer ${layers}, map.ply corridor ${hasCorridor}`);
    if (hasCorridor) {
      const ns = [...samples];
      const before = await page.evaluate((ns) => ns.map((n) => window.graspmap.voxel(n).colour), ns);
      const toggle = (on) => page.evaluate((on) => {
        const b = document.getElementById('show-corridor');
        b.checked = on; b.dispatchEvent(new Event('change'));
      }, on);
      await toggle(true);
      const shown = await page.evaluate((ns) => ns.map((n) => window.graspmap.voxel(n)), ns);
      await toggle(false);
      const after = await page.evaluate((ns) => ns.map((n) => window.graspmap.voxel(n).colour), ns);
      let recoloured = 0;
      ns.forEach((n, q) => {
        const failed = shown[q].corridor.filter((f) => f).length;
        const want = failed === rolls ? '214,39,40' : failed ? '255,127,14' : before[q].join();
        if (shown[q].colour.join() !== want) fail(`voxel ${n}: ${failed} rolls failed, coloured ${shown[q].colour} with the layer on`);
        if (after[q].join() !== before[q].join()) fail(`voxel ${n}: coloured ${after[q]} once the layer is off, ${before[q]} before`);
        recoloured += failed > 0;
      });
      if (!recoloured) fail('no sampled voxel has a failed corridor');
      console.log(`  corridor: ${recoloured} of ${ns.length} sampled voxels recoloured, back to their scores when off`);
    }
    // The filters: the removed voxels as map.ply has them (indices and the
    // filters' bits), the sphere and the cone as grasps.json gives them.
    const filtersDoc = graspsDoc.candidate_filters;
    const pageFiltered = await page.evaluate(() => window.graspmap.filtered());
    if (hasFiltered !== (pageFiltered !== null)) fail(`filtered voxels: page ${pageFiltered !== null}, map.ply ${hasFiltered}`);
    if (hasFiltered) {
      if (pageFiltered.length !== filteredVertex.length) fail(`filtered: page ${pageFiltered.length}, map.ply ${filteredVertex.length}`);
      filteredVertex.forEach((v, f) => {
        const want = plyVertex(v), ijk = ['x', 'y', 'z'].map((a) => Math.round(want[a] / leaf - 0.5));
        if (pageFiltered[f].ijk.join() !== ijk.join() || pageFiltered[f].by !== want.filtered)
          fail(`filtered voxel ${f}: page (${pageFiltered[f].ijk}) by ${pageFiltered[f].by}, map.ply (${ijk}) by ${want.filtered}`);
      });
      if (filteredVertex.length * rolls !== filtersDoc.candidates_filtered)
        fail(`${filteredVertex.length} filtered voxels x ${rolls} rolls, grasps.json ${filtersDoc.candidates_filtered}`);
      const shapes = await page.evaluate(() => window.graspmap.shapes());
      if (filtersDoc.reach && (shapes.reach.centre.join() !== filtersDoc.reach.centre.join() ||
                               shapes.reach.radius !== filtersDoc.reach.radius))
        fail(`reach sphere ${JSON.stringify(shapes.reach)}, grasps.json ${JSON.stringify(filtersDoc.reach)}`);
      if (filtersDoc.approach_cone) {
        const a = filtersDoc.approach_cone.axis, len = Math.hypot(...a);
        if (shapes.cone.degrees !== filtersDoc.approach_cone.degrees ||
            shapes.cone.axis.some((c, i) => Math.abs(c - a[i] / len) > 1e-6))
          fail(`approach cone ${JSON.stringify(shapes.cone)}, grasps.json ${JSON.stringify(filtersDoc.approach_cone)}`);
      }
      if (!layers.includes('show-filtered') || !layers.includes('show-reach')) fail(`filter layers missing: ${layers}`);
      console.log(`  filters: ${pageFiltered.length} filtered voxels as map.ply has them, ` +
                  `${filtersDoc.reach ? 'reach sphere' : ''} ${filtersDoc.approach_cone ? 'approach cone' : ''} as grasps.json gives them`);
    }
    // The best grasps' markers: one per grasp, numbered by rank, labels apart.
    const marks = await page.evaluate(() => window.graspmap.markers());
    if (marks.length !== grasps || marks.some((m, i) => m.rank !== graspList[i].rank || m.text !== String(m.rank)))
      fail('markers: ' + JSON.stringify(marks.map((m) => m.text)) + ', grasps.json ranks ' + graspList.map((g) => g.rank));
    const shownMarks = marks.filter((m) => m.shown);
    if (grasps && !shownMarks.length) fail('no grasp marker is shown');
    for (const a of shownMarks) for (const b of shownMarks)
      if (a !== b && Math.abs(a.lx - b.lx) < 22 && Math.abs(a.ly - b.ly) < 17) fail(`labels ${a.rank} and ${b.rank} overlap`);
    const level = await page.evaluate(() => window.graspmap.level());
    const timing = await page.evaluate(() => ({decoded: window.graspmap.decodedMs, first: window.graspmap.firstPictureMs}));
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
    const png = await page.screenshot({path: shot, timeout: 120000});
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
    console.log(`  decoded ${samples.size} sampled voxels (${scoredSamples} scored, ${fragileSamples} fragile) as map.ply has them; ` +
                `${marks.length} numbered markers; drawn as ${level.points} points (blocks of ${level.block}^3); ` +
                `decoded at ${(timing.decoded / 1000).toFixed(2)} s, first picture at ${(timing.first / 1000).toFixed(2)} s`);
  } finally {
    await browser.close();
  }
})().catch((e) => fail(e.stack || String(e)));
