// Browser test of the README's main job in the live monitor: `cloudforge run
// pipelines/scan_to_model.json --monitor` draws the 21 stages as a DAG (four scan chains fanning
// into registration, the mesh and its cloud meeting again), every stage reaches done, and the
// coloured model's preview loads. Screenshots are kept as artefacts (monitor-scan_to_model.png).
const fs = require('fs');
const path = require('path');
const { main, check, openPage, tempDir } = require('./harness.cjs');

main('browser.scan_to_model', async (t) => {
  const dir = tempDir('scan_to_model');
  try {
    const pipeline = path.join(__dirname, '..', '..', 'pipelines', 'scan_to_model.json');
    const stages = JSON.parse(fs.readFileSync(pipeline, 'utf8')).pipeline;
    const browser = await t.browser();
    const live = await t.start([
      'run',
      pipeline,
      '--var',
      `out=${dir}`,
      '--monitor',
      '--workdir',
      path.join(dir, 'run'),
    ]);
    const page = await openPage(browser, live.url);
    t.pages.push(page);
    await page.waitForSelector('.stage');
    await page.waitForFunction(
      () => ['ok', 'failed'].includes(document.getElementById('run-status').dataset.status),
      null,
      { timeout: 300000 },
    );
    check(
      (await page.locator('#run-status').getAttribute('data-status')) === 'ok',
      'the main job finished ok',
    );
    const boxes = await page.evaluate(() =>
      Array.from(document.querySelectorAll('.stage'), (s) => {
        const r = s.getBoundingClientRect();
        return { tag: s.dataset.tag, state: s.dataset.state, x: r.left, y: r.top };
      }),
    );
    check(boxes.length === stages.length, `the graph shows all ${stages.length} stages`);
    check(
      boxes.every((b) => b.state === 'done'),
      `every stage is done (${boxes.filter((b) => b.state !== 'done').map((b) => b.tag)})`,
    );
    const at = Object.fromEntries(boxes.map((b) => [b.tag, b]));
    const chains = ['normals0', 'normals1', 'normals2', 'normals3'].map((tag) => at[tag]);
    check(
      chains.every((c) => c.x < at.registered.x),
      'the four scan chains lie left of registration (layered left to right)',
    );
    check(
      new Set(chains.map((c) => Math.round(c.y))).size === 4,
      'the four chains are drawn side by side (fan-in visible)',
    );
    check(
      at.colored.x > at.simplified.x && at.colored.x > at.clean.x,
      'colouring joins two branches',
    );
    await page.screenshot({ path: path.join(t.opts.artifacts, 'monitor-scan_to_model.png') });
    await page.click('.stage[data-tag="colored"]');
    await page.waitForFunction(() => document.body.dataset.preview === 'colored', null, {
      timeout: 60000,
    });
    const points = Number(await page.locator('#status').getAttribute('data-points'));
    check(points > 10000, `the coloured model's preview loads (${points} vertices)`);
    await page.screenshot({ path: path.join(t.opts.artifacts, 'monitor-scan_to_model-model.png') });
    check((await t.stop(live)) === 0, 'run --monitor exits 0 after the main job');
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});
