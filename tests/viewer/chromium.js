// Headless Chromium with WebGL through SwiftShader (../shared/spec/design-notes.md),
// a fresh profile each time: shared by the viewer test and the timing script.
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const { chromium } = require('playwright-core');

async function launch(executablePath) {
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'graspmap-chromium-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath,
    headless: true,
    viewport: {width: 1280, height: 800},
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  const close = async () => {
    await context.close();
    fs.rmSync(userDataDir, {recursive: true, force: true});
  };
  return {context, page: context.pages()[0] || await context.newPage(), close};
}

module.exports = { launch };
