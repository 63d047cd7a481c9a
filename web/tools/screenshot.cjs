// Writes a PNG of the viewer showing FILE... (`cloudforge view FILE... --color MODE`), for the
// docs: headless chromium as in the browser tests, the 3D view with its legend, no panel.
//
//   node web/tools/screenshot.cjs --cli build/cloudforge \
//     --out docs/images/tabletop_clusters.png --color cluster_id FILE...
//
// --synthetic DIR writes the browser tests' labelled spheres to DIR/labelled_spheres.pcd and
// shows that instead of FILE. --width/--height: the page size (default 1280 x 800);
// --point-size: pixels (default the viewer's 2). Needs
// playwright-core on NODE_PATH (scripts/viewer_screenshot.sh sets it).
const fs = require('fs');
const path = require('path');
const {
  chromiumPath,
  launchBrowser,
  openPage,
  startServer,
  stopServer,
} = require('../tests/harness.cjs');
const { writeLabelledCloud } = require('../tests/labelled_cloud.cjs');

function parse(argv) {
  const o = { cli: null, out: null, color: null, width: 1280, height: 800, files: [] };
  const valued = [
    '--cli',
    '--out',
    '--color',
    '--synthetic',
    '--width',
    '--height',
    '--point-size',
  ];
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    if (valued.includes(a)) {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      o[a.slice(2).replace('point-size', 'pointSize')] = argv[++i];
    } else if (a.startsWith('--')) {
      throw new Error(`unknown option ${a}`);
    } else {
      o.files.push(a);
    }
  }
  if (o.synthetic) {
    fs.mkdirSync(o.synthetic, { recursive: true });
    const file = path.join(o.synthetic, 'labelled_spheres.pcd');
    writeLabelledCloud(file);
    o.files = [file];
  }
  if (!o.cli || !o.out || o.files.length === 0)
    throw new Error(
      'usage: screenshot.cjs --cli CLOUDFORGE --out PNG [--color MODE] [--width W] ' +
        '[--height H] [--point-size PX] (FILE... | --synthetic DIR)',
    );
  o.width = Number(o.width);
  o.height = Number(o.height);
  if (!(o.width >= 200 && o.height >= 200)) throw new Error('--width/--height: at least 200');
  if (o.pointSize !== undefined && !(Number(o.pointSize) >= 1 && Number(o.pointSize) <= 10))
    throw new Error('--point-size: 1 to 10 (pixels)');
  return o;
}

async function screenshot(o) {
  if (!chromiumPath()) throw new Error('chromium is not installed (scripts/setup.sh installs it)');
  const argv = ['view', ...o.files];
  if (o.color) argv.push('--color', o.color);
  const server = await startServer(o.cli, argv);
  const browser = await launchBrowser();
  try {
    const page = await openPage(browser, server.url, { width: o.width, height: o.height });
    const state = await page.evaluate(() => ({
      errors: window.cloudforge.errors,
      fatal: window.cloudforge.fatal,
      mode: window.cloudforge.viewer.settings.colorMode,
    }));
    if (state.fatal || state.errors.length)
      throw new Error(`the page failed: ${state.fatal || state.errors.join('; ')}`);
    if (o.pointSize !== undefined) await page.locator('#point-size').fill(String(o.pointSize));
    await page.evaluate(() => {
      for (const id of ['help', 'status']) document.getElementById(id).hidden = true;
      document.getElementById('panel').style.display = 'none'; // the view takes the page
    });
    // The view resizes to the page and redraws: wait two frames.
    await page.evaluate(
      () => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))),
    );
    await page.evaluate(() => window.cloudforge.viewer.fitToView());
    await page.waitForTimeout(300);
    fs.mkdirSync(path.dirname(path.resolve(o.out)), { recursive: true });
    await page.locator('#view').screenshot({ path: o.out });
    return state.mode;
  } finally {
    await browser.close();
    await stopServer(server);
  }
}

if (require.main === module) {
  let o;
  try {
    o = parse(process.argv.slice(2));
  } catch (e) {
    console.error(`screenshot: ${e.message}`);
    process.exit(2);
  }
  screenshot(o).then(
    (mode) => console.log(`screenshot: ${o.out} (colour mode ${mode})`),
    (e) => {
      console.error(`screenshot: ${e.message}`);
      process.exit(1);
    },
  );
}

module.exports = { screenshot };
