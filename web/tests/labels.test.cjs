// Browser test of label colouring: `cloudforge view FILE --color cluster_id` on a segmented
// cloud starts in that mode, the legend lists the labels instead of a ramp, the pixels drawn for
// each cluster are its palette colour (different for every cluster), and the docs screenshot
// tool (web/tools/screenshot.cjs) writes a PNG of it; `serve --color` keeps the mode until a
// file is opened.
const fs = require('fs');
const path = require('path');
const { pathToFileURL } = require('url');
const { main, check, openPage, tempDir } = require('./harness.cjs');
const { writeLabelledCloud } = require('./labelled_cloud.cjs');
const { screenshot } = require('../tools/screenshot.cjs');

async function settle(page) {
  await page.evaluate(
    () => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))),
  );
}

// The most frequent drawn colour at up to 15 points of each sphere that face the camera (a noise
// point may lie in front of one of them).
function drawnSphereColours(page, spheres) {
  return page.evaluate((spheres) => {
    const v = window.cloudforge.viewer;
    const d = v.layers[0].points.userData.data;
    const V = v.layers[0].points.position.constructor;
    const eye = v.camera.position;
    return spheres.map((s) => {
      const colors = {};
      let tried = 0;
      for (let i = 0; i < d.count && tried < 15; ++i) {
        if (d.fields.cluster_id[i] !== s.label) continue;
        const p = new V(d.positions[3 * i], d.positions[3 * i + 1], d.positions[3 * i + 2]);
        const outward = p
          .clone()
          .sub(new V(...s.center))
          .normalize();
        if (outward.dot(eye.clone().sub(p).normalize()) < 0.8) continue;
        ++tried;
        const at = v.screenPosition(p);
        const key = v.pixelAt(at.x, at.y).join(',');
        colors[key] = (colors[key] || 0) + 1;
      }
      const best = Object.entries(colors).sort((a, b) => b[1] - a[1])[0];
      return best ? best[0].split(',').map(Number) : null;
    });
  }, spheres);
}

async function testLabels(t, dir) {
  const file = path.join(dir, 'labelled.pcd');
  const cloud = writeLabelledCloud(file);
  const labels = cloud.spheres.length + 1; // the spheres and the table; -1 is not counted
  const { labelColor } = await import(pathToFileURL(path.join(__dirname, '../src/palette.js')));
  const server = await t.start(['view', file, '--color', 'cluster_id']);
  const info = await (await fetch(`${server.url}api/layers/0/info`)).json();
  const field = info.fields.find((f) => f.name === 'cluster_id');
  check(field && field.label && field.label_count === labels + 1, 'the server marks a label field');
  const page = await openPage(await t.browser(), server.url);
  t.pages.push(page);
  const mode = await page.evaluate(() => window.cloudforge.viewer.settings.colorMode);
  check(mode === 'field:cluster_id', `the page starts in --color's mode (${mode})`);
  check((await page.locator('#color-mode').inputValue()) === mode, 'the menu shows it');
  check(
    (await page.locator('#legend-labels').isVisible()) &&
      !(await page.locator('#legend-ramp').isVisible()),
    'the legend lists labels instead of a ramp',
  );
  const swatches = await page.locator('#legend-labels li[data-label]').count();
  const count = Number(await page.locator('#legend-labels').getAttribute('data-count'));
  check(
    swatches === labels + 1 && count === labels,
    `legend: ${count} labels, ${swatches} swatches with the unlabelled one`,
  );
  await page.locator('#point-size').fill('6');
  await settle(page);
  const drawn = await drawnSphereColours(page, cloud.spheres);
  const near = (a, b, tol) => a.every((x, c) => Math.abs(x - b[c]) <= tol);
  for (const [i, s] of cloud.spheres.entries()) {
    const want = labelColor(s.label, [0, 0, 0]).map((x) => Math.round(x * 255));
    check(drawn[i] && near(drawn[i], want, 4), `cluster ${s.label} drawn ${drawn[i]} (${want})`);
    for (let j = 0; j < i; ++j)
      check(!near(drawn[i], drawn[j], 30), `clusters ${j} and ${s.label} are drawn apart`);
  }
  await page.screenshot({ path: path.join(t.opts.artifacts, 'viewer-labels.png') });
  await page.selectOption('#color-mode', 'height');
  await settle(page);
  check(
    (await page.locator('#legend-ramp').isVisible()) &&
      !(await page.locator('#legend-labels').isVisible()),
    'height brings the ramp back',
  );
  await page.close();
  t.pages.pop();
  await t.stop(server);

  const png = path.join(t.opts.artifacts, 'tabletop_clusters.png');
  const shown = await screenshot({
    cli: t.opts.cli,
    out: png,
    color: 'cluster_id',
    width: 900,
    height: 600,
    files: [file],
  });
  check(
    shown === 'field:cluster_id' && fs.readFileSync(png).subarray(1, 4).toString() === 'PNG',
    `the screenshot tool wrote ${png}`,
  );
}

// `serve --root DIR --color cluster_id`: no layer yet, the menu already holds the mode; the
// file opened from the browser list is coloured by its labels.
async function testServe(t, dir) {
  const server = await t.start(['serve', '--root', dir, '--color', 'cluster_id']);
  const page = await openPage(await t.browser(), server.url);
  t.pages.push(page);
  check(
    (await page.locator('#color-mode').inputValue()) === 'field:cluster_id',
    'serve: the menu holds --color before any file is open',
  );
  await page.click('#file-list li.file');
  await page.waitForFunction(() => window.cloudforge.viewer.layers.some((l) => l.loaded));
  await settle(page);
  check(
    (await page.locator('#legend-labels').isVisible()) &&
      (await page.locator('#color-mode').inputValue()) === 'field:cluster_id',
    'serve: the opened file is coloured by cluster_id',
  );
  await page.close();
  t.pages.pop();
  await t.stop(server);
}

main('browser.labels', async (t) => {
  const dir = tempDir('labels');
  try {
    await testLabels(t, dir);
    await testServe(t, dir);
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});
