// Browser test of big meshes (issue 17): above the face budget the page draws the server's coarse
// mesh first, then swaps in the full one; picking works on what is shown; a small mesh is sent
// whole with no coarse version.
const fs = require('fs');
const path = require('path');
const { main, check, openPage, tempDir } = require('./harness.cjs');
const { writeGridMesh } = require('./big_mesh.cjs');

async function infoOf(url, id) {
  return (await fetch(`${url}api/layers/${id}/info`)).json();
}

async function testCoarseThenFull(t, dir) {
  const big = writeGridMesh(path.join(dir, 'big.ply'), 1001); // 2M faces
  const small = writeGridMesh(path.join(dir, 'small.ply'), 40);
  const server = await t.start(['view', path.join(dir, 'big.ply'), path.join(dir, 'small.ply')]);
  const info = await infoOf(server.url, 0);
  check(info.triangles === big.triangles, `server reads ${info.triangles} triangles`);
  check(
    info.coarse && info.coarse.triangles < big.triangles / 4 && info.coarse.triangles > 1000,
    `a coarse mesh of ${info.coarse && info.coarse.triangles} triangles is announced`,
  );
  check((await infoOf(server.url, 1)).coarse === null, 'the small mesh has no coarse version');

  const page = await openPage(await t.browser(), server.url);
  t.pages.push(page);
  await page.waitForFunction(() => window.cloudforge.viewer.layers[0].level === 'full', null, {
    timeout: 180000,
    polling: 200,
  });
  const levels = await page.evaluate(() => window.cloudforge.viewer.layers.map((l) => l.levels));
  const [first, second] = levels[0];
  check(
    levels[0].length === 2 && first.level === 'coarse' && first.frames >= 1,
    `the coarse mesh was drawn first (${JSON.stringify(first)})`,
  );
  check(
    first.triangles === info.coarse.triangles && first.vertices === info.coarse.vertices,
    'it is the coarse mesh the server announced',
  );
  check(
    second.level === 'full' && second.triangles === big.triangles,
    `then the full mesh (${second.triangles} triangles)`,
  );
  check(
    levels[1].length === 1 && levels[1][0].level === 'full',
    'the small mesh is drawn whole at once',
  );
  await page.evaluate(
    () => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))),
  );
  const block = page.locator('.layer-info[data-layer="0"]');
  check(
    (await block.getAttribute('data-level')) === 'full' &&
      Number(await block.getAttribute('data-triangles')) === big.triangles &&
      (await block.innerText()).includes('full mesh'),
    'the info panel says the full mesh is shown',
  );
  check(
    (await page.locator('#status').innerText()).includes(
      (big.triangles + small.triangles).toLocaleString('en'),
    ),
    'the status line counts the full triangles',
  );
  const pixels = await page.evaluate(() => window.cloudforge.viewer.nonBackgroundPixels());
  check(pixels > 2000, `the mesh is drawn (${pixels} pixels)`);

  // Picking reads the geometry shown: a full-mesh vertex under the cursor.
  const target = await page.evaluate(() => {
    const v = window.cloudforge.viewer;
    const d = v.layers[0].points.userData.data;
    const i = Math.floor(d.count / 2) + 500;
    const p = new v.layers[0].points.position.constructor(
      d.positions[3 * i],
      d.positions[3 * i + 1],
      d.positions[3 * i + 2],
    );
    return v.screenPosition(p);
  });
  await page.mouse.click(target.x, target.y);
  const picked = ((await page.locator('#pick').getAttribute('data-picked')) || '')
    .split(',')
    .map(Number);
  check(picked.length === 3 && picked.every(Number.isFinite), `picked ${picked.join(', ')}`);
  check((await page.locator('#pick').innerText()).includes('index'), 'by its full-mesh index');
  await page.screenshot({ path: path.join(t.opts.artifacts, 'mesh-stream-full.png') });
  await page.close();
  await t.stop(server);
}

main('browser.mesh_stream', async (t) => {
  const dir = tempDir('mesh-stream');
  try {
    await testCoarseThenFull(t, dir);
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});
