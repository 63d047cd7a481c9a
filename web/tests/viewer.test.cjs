// Browser test of `cloudforge view`: a synthetic scan and a mesh load, the point count is shown,
// the canvas is drawn, render and colour modes switch, picking and measuring work, LOD
// streaming kicks in above the point budget, and (with $CLOUDFORGE_DATA) every sample file loads.
const fs = require('fs');
const path = require('path');
const { plyMeshHeader } = require('./big_mesh.cjs');
const { main, check, openPage, run, tempDir } = require('./harness.cjs');

// An ASCII PLY UV sphere with vertex colours: a mesh that needs no data files.
function writeSphere(file, rings = 16, segments = 24) {
  const v = [],
    f = [];
  for (let r = 0; r <= rings; ++r) {
    const phi = (Math.PI * r) / rings;
    for (let s = 0; s < segments; ++s) {
      const theta = (2 * Math.PI * s) / segments;
      const x = Math.sin(phi) * Math.cos(theta),
        y = Math.sin(phi) * Math.sin(theta),
        z = Math.cos(phi);
      v.push(
        `${x + 3} ${y} ${z} ${Math.round(127 + 127 * x)} ${Math.round(127 + 127 * y)} ${Math.round(127 + 127 * z)}`,
      );
    }
  }
  for (let r = 0; r < rings; ++r) {
    for (let s = 0; s < segments; ++s) {
      const a = r * segments + s,
        b = r * segments + ((s + 1) % segments);
      f.push(`3 ${a} ${a + segments} ${b}`, `3 ${b} ${a + segments} ${b + segments}`);
    }
  }
  fs.writeFileSync(file, [plyMeshHeader('ascii', v.length, f.length), ...v, ...f, ''].join('\n'));
  return { vertices: v.length, triangles: f.length };
}

async function infoOf(url, id) {
  return (await fetch(`${url}api/layers/${id}/info`)).json();
}

async function shot(page, artifacts, name) {
  await page.screenshot({ path: path.join(artifacts, `${name}.png`) });
}

async function settle(page) {
  await page.evaluate(
    () => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))),
  );
}

async function testViewer(t, dir) {
  const { artifacts } = t.opts;
  run(t.opts.cli, '-q', 'sample', dir, '--scans', '1', '--width', '160', '--height', '120');
  const scan = path.join(dir, 'scan_00.pcd');
  const sphere = writeSphere(path.join(dir, 'sphere.ply'));
  const server = await t.start(['view', scan, path.join(dir, 'sphere.ply')]);
  const scanInfo = await infoOf(server.url, 0);
  check(scanInfo.points > 1000, `server reports ${scanInfo.points} finite scan points`);
  const page = await openPage(await t.browser(), server.url);
  t.pages.push(page);
  const errors = await page.evaluate(() => window.cloudforge.errors);
  check(errors.length === 0, `layers loaded without errors (${errors.join('; ')})`);
  const shownCount = await page.locator('.layer-info[data-layer="0"]').getAttribute('data-points');
  check(Number(shownCount) === scanInfo.points, `info panel shows ${shownCount} points`);
  const infoText = await page.locator('#info').innerText();
  check(
    infoText.includes(String(scanInfo.points)) && infoText.includes(String(sphere.triangles)),
    'info panel lists the point and triangle counts',
  );
  const status = await page.locator('#status').getAttribute('data-points');
  check(
    Number(status) === scanInfo.points + sphere.vertices,
    `status line counts ${status} points`,
  );
  const pixels = await page.evaluate(() => window.cloudforge.viewer.nonBackgroundPixels());
  check(pixels > 2000, `canvas is drawn (${pixels} pixels differ from the background)`);
  await shot(page, artifacts, 'viewer-default');

  const counts = {};
  for (const mode of ['points', 'mesh', 'wireframe', 'points+mesh']) {
    await page.selectOption('#render-mode', mode);
    await settle(page);
    counts[mode] = await page.evaluate(() => window.cloudforge.viewer.nonBackgroundPixels());
    check(counts[mode] > 1000, `render mode ${mode} draws (${counts[mode]} pixels)`);
    await shot(page, artifacts, `viewer-${mode.replace('+', '-')}`);
  }
  check(counts.mesh !== counts.wireframe, 'mesh and wireframe differ');
  await page.selectOption('#shading', 'flat');
  await page.selectOption('#render-mode', 'auto');
  for (const mode of ['height', 'normal', 'field:intensity', 'rgb']) {
    await page.selectOption('#color-mode', mode);
    await settle(page);
    const legend = await page.locator('#legend').isVisible();
    check(
      legend === (mode === 'height' || mode.startsWith('field:')),
      `colour mode ${mode} (legend ${legend ? 'shown' : 'hidden'})`,
    );
    await shot(page, artifacts, `viewer-color-${mode.replace(':', '-')}`);
    if (mode === 'height') {
      // Both layers share one height range: the union of their boxes' z.
      const r = await page.evaluate(() => {
        const v = window.cloudforge.viewer;
        return {
          shared: v.settings.ranges.height,
          lo: Math.min(...v.layers.map((l) => l.info.bbox.min[2])),
          hi: Math.max(...v.layers.map((l) => l.info.bbox.max[2])),
        };
      });
      check(
        r.shared && r.shared.min === r.lo && r.shared.max === r.hi,
        `height range is the union of the layers (${JSON.stringify(r)})`,
      );
    }
  }
  // The point-size slider restyles without recomputing or re-uploading colours.
  const colorVersion = () =>
    page.evaluate(() =>
      window.cloudforge.viewer.layers
        .map((l) => l.points.geometry.getAttribute('color').version)
        .join(','),
    );
  const before = await colorVersion();
  await page.locator('#point-size').fill('5');
  await settle(page);
  check(
    (await colorVersion()) === before &&
      (await page.evaluate(() => window.cloudforge.viewer.layers[0].points.material.size)) === 5,
    'point size changes without recolouring',
  );
  await page.check('#show-normals');
  await page.check('#show-bbox');
  await settle(page);
  await shot(page, artifacts, 'viewer-normals-bbox');

  // Pick: click where a scan point is drawn; the panel shows a point within the pick radius.
  const target = await page.evaluate(() => {
    const v = window.cloudforge.viewer;
    const d = v.layers[0].points.userData.data;
    const i = Math.floor(d.count / 2);
    const p = { x: d.positions[3 * i], y: d.positions[3 * i + 1], z: d.positions[3 * i + 2] };
    return {
      p,
      screen: v.screenPosition(new v.layers[0].points.position.constructor(p.x, p.y, p.z)),
    };
  });
  await page.mouse.click(target.screen.x, target.screen.y);
  const picked = ((await page.locator('#pick').getAttribute('data-picked')) || '')
    .split(',')
    .map(Number);
  check(picked.length === 3 && picked.every(Number.isFinite), `picked point ${picked.join(', ')}`);
  const pickedScreen = await page.evaluate(([x, y, z]) => {
    const v = window.cloudforge.viewer;
    return v.screenPosition(new v.layers[0].points.position.constructor(x, y, z));
  }, picked);
  check(
    Math.hypot(pickedScreen.x - target.screen.x, pickedScreen.y - target.screen.y) <= 8.5,
    'the picked point is drawn under the cursor',
  );
  check(
    (await page.locator('#pick').innerText()).includes('intensity'),
    "pick shows the point's fields",
  );

  // Measure between two picks.
  await page.click('#measure');
  await page.mouse.click(target.screen.x, target.screen.y);
  const a = (await page.locator('#pick').getAttribute('data-picked')).split(',').map(Number);
  const sphereCenter = await page.evaluate(() => {
    const v = window.cloudforge.viewer;
    const d = v.layers[1].points.userData.data;
    const p = [d.positions[0], d.positions[1], d.positions[2]];
    return { p, s: v.screenPosition(new v.layers[1].points.position.constructor(...p)) };
  });
  await page.mouse.click(sphereCenter.s.x, sphereCenter.s.y);
  const b = (await page.locator('#pick').getAttribute('data-picked')).split(',').map(Number);
  const distance = Number(await page.locator('#distance').getAttribute('data-distance'));
  const expected = Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  check(Math.abs(distance - expected) < 1e-5 && distance > 0, `measured distance ${distance}`);
  await shot(page, artifacts, 'viewer-measure');

  // Layer toggle, first-person mode and the screenshot button.
  await page.uncheck('#layers input[data-layer="1"]');
  await settle(page);
  check(
    Number(await page.locator('#status').getAttribute('data-points')) === scanInfo.points,
    'hiding a layer hides its points',
  );
  await page.check('#layers input[data-layer="1"]');
  await page.click('#walk');
  await page.keyboard.down('KeyW');
  await page.waitForTimeout(300);
  await page.keyboard.up('KeyW');
  check(
    (await page.evaluate(() => window.cloudforge.viewer.nonBackgroundPixels())) > 0,
    'first-person mode renders',
  );
  await page.click('#walk');
  await page.click('#fit');
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#screenshot')]);
  const png = path.join(artifacts, 'screenshot-button.png');
  await download.saveAs(png);
  check(fs.readFileSync(png).subarray(1, 4).toString() === 'PNG', 'screenshot button saves a PNG');
  await page.close();
  await t.stop(server);
}

async function testLod(t, dir) {
  const scan = path.join(dir, 'scan_00.pcd');
  const server = await t.start(['view', scan, '--point-budget', '1000']);
  const info = await infoOf(server.url, 0);
  check(
    info.lod && info.lod.nodes > 1,
    `LOD tree with ${info.lod && info.lod.nodes} nodes above the budget`,
  );
  const page = await openPage(await t.browser(), server.url);
  t.pages.push(page);
  await page.waitForFunction(() => window.cloudforge.viewer.layers[0].loadedNodes() > 1, null, {
    timeout: 60000,
  });
  const shown = Number(await page.locator('#status').getAttribute('data-points'));
  check(shown > 0 && shown < info.points, `LOD shows ${shown} of ${info.points} points`);
  check((await page.locator('#status').innerText()).includes('LOD'), 'status says LOD');
  check(
    (await page.evaluate(() => window.cloudforge.viewer.nonBackgroundPixels())) > 500,
    'LOD cloud is drawn',
  );
  await page.check('#show-normals');
  check(
    await page.evaluate(() =>
      window.cloudforge.viewer.layers[0].nodes.some((n) => n.normalLines && n.normalLines.visible),
    ),
    'LOD nodes draw normal lines',
  );
  await page.uncheck('#show-normals');
  await shot(page, t.opts.artifacts, 'viewer-lod');
  await page.close();
  await t.stop(server);
}

// Every sample file of $CLOUDFORGE_DATA: each loads in the page without an error.
async function testRealData(t) {
  const data = process.env.CLOUDFORGE_DATA;
  if (!data || !fs.existsSync(data)) {
    console.log('real data: CLOUDFORGE_DATA unset, skipped');
    return;
  }
  const files = [];
  for (const sub of ['clouds', 'meshes', 'rgbd']) {
    const folder = path.join(data, sub);
    if (!fs.existsSync(folder)) continue;
    for (const f of fs.readdirSync(folder).sort())
      if (/\.(pcd|ply|obj|xyz)$/i.test(f)) files.push(path.join(folder, f));
  }
  // One server and page for all of them; each layer is then shown alone and must be drawn.
  const server = await t.start(['view', ...files]);
  const page = await openPage(await t.browser(), server.url);
  t.pages.push(page);
  const errors = await page.evaluate(() => window.cloudforge.errors);
  check(
    errors.length === 0,
    `${files.length} sample files load without errors (${errors.join('; ')})`,
  );
  for (let i = 0; i < files.length; ++i) {
    const result = await page.evaluate((id) => {
      const v = window.cloudforge.viewer;
      for (const l of v.layers) l.visible = l.id === id;
      v.applySettings();
      v.fitToView();
      const layer = v.layers.find((l) => l.id === id);
      return { points: layer ? layer.shownPoints() : 0, pixels: v.nonBackgroundPixels() };
    }, i);
    check(
      result.points > 0 && result.pixels > 100,
      `${path.basename(files[i])}: ${result.points} points, ${result.pixels} pixels drawn`,
    );
    await shot(page, t.opts.artifacts, `data-${path.basename(files[i]).replace(/\.[^.]+$/, '')}`);
  }
  await page.close();
  t.pages.pop();
  await t.stop(server);
}

main('browser.viewer', async (t) => {
  const dir = tempDir('viewer');
  try {
    await testViewer(t, dir);
    await testLod(t, dir);
    await testRealData(t);
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});
