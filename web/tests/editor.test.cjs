// Browser test of the pipeline editor (`cloudforge serve --root WS`): a pipeline built by drag
// and drop (reader -> voxel -> outlier removal -> writer), an invalid parameter flagged at its
// field and fixed, saved, run with every stage reaching done in the canvas and a preview loaded;
// the saved JSON passes `cloudforge validate` and reopens in the editor as the same graph.
const { execFileSync } = require('child_process');
const fs = require('fs');
const path = require('path');
const { main, check, openPage, run, tempDir } = require('./harness.cjs');

const graphOf = (page) =>
  page.evaluate(() =>
    window.cloudforge.editor.nodes.map((n) => ({
      tag: n.tag,
      type: n.type,
      inputs: n.inputs,
      params: Object.fromEntries(Object.entries(n.params).sort()),
    })),
  );

async function addStage(page, type, x, y) {
  await page.fill('#palette-search', type);
  await page.dragAndDrop(`.palette-item[data-type="${type}"]`, '#stage-graph', {
    targetPosition: { x, y },
  });
  await page.waitForSelector(`.stage[data-type="${type}"]`);
}

async function setField(page, tag, param, value) {
  await page.click(`.stage[data-tag="${tag}"]`);
  await page.waitForSelector(`#stage-form[data-tag="${tag}"]`);
  const checks = Number(await page.evaluate(() => document.body.dataset.checks || 0));
  await page.fill(`#stage-form .field[data-param="${param}"] input`, value);
  await page.press(`#stage-form .field[data-param="${param}"] input`, 'Tab');
  // The server's answer to this edit.
  await page.waitForFunction((n) => Number(document.body.dataset.checks) > n, checks);
}

main('browser.editor', async (t) => {
  const ws = tempDir('editor');
  try {
    // A small cloud in the workspace (the synthetic scanner: no file from outside needed).
    run(
      t.opts.cli,
      'sample',
      path.join(ws, 'data'),
      '--scans',
      '1',
      '--width',
      '80',
      '--height',
      '60',
    );
    const server = await t.start(['serve', '--root', ws]);
    check(/\?token=[0-9a-f]{32}$/.test(server.printed), 'serve prints its URL with a token');
    const page = await openPage(await t.browser(), server.printed, { width: 1280, height: 800 });
    t.pages.push(page);
    await page.waitForSelector('.palette-item');
    const modules = await page.$$eval('.palette-group', (g) => g.map((e) => e.dataset.module));
    check(
      ['filters', 'readers', 'writers'].every((m) => modules.includes(m)),
      `the palette groups stages by module (${modules.join(', ')})`,
    );
    await page.fill('#palette-search', 'outlier');
    const found = await page.$$eval('.palette-item', (items) => items.map((i) => i.dataset.type));
    check(
      found.includes('filters.statistical_outlier') && !found.includes('readers.pcd'),
      `the palette search narrows it (${found.join(', ')})`,
    );

    // Two rows: the stage form, open after each drop, narrows the canvas.
    await addStage(page, 'readers.pcd', 100, 60);
    await addStage(page, 'filters.voxel', 100, 220);
    await addStage(page, 'filters.statistical_outlier', 300, 60);
    await addStage(page, 'writers.ply', 300, 220);
    // A stage too many, removed again from its form.
    await addStage(page, 'filters.voxel', 480, 300);
    await page.click('.stage[data-tag="voxel2"]');
    await page.click('#remove-stage');
    await page.waitForFunction(() => document.querySelectorAll('#stage-graph .stage').length === 4);
    check((await page.$('.stage[data-tag="voxel2"]')) === null, 'a stage is removed from its form');
    // Boxes move by hand.
    const before = await page.locator('.stage[data-tag="ply"]').boundingBox();
    await page.mouse.move(before.x + 60, before.y + 20);
    await page.mouse.down();
    await page.mouse.move(before.x + 100, before.y + 50, { steps: 4 });
    await page.mouse.up();
    const after = await page.locator('.stage[data-tag="ply"]').boundingBox();
    check(
      after.x - before.x === 40 && after.y - before.y === 30,
      `a box is dragged by hand (moved ${after.x - before.x}, ${after.y - before.y})`,
    );
    const tags = ['pcd', 'voxel', 'statistical_outlier', 'ply'];
    for (let i = 0; i + 1 < tags.length; ++i) {
      await page.dragAndDrop(
        `.stage[data-tag="${tags[i]}"] .port.out`,
        `.stage[data-tag="${tags[i + 1]}"] .port.in`,
      );
    }
    check((await page.$$('#stage-graph path.edge')).length === 3, 'three wires connect the stages');
    await page.click('#auto-layout');

    await setField(page, 'pcd', 'filename', 'data/scan_00.pcd');
    await setField(page, 'ply', 'filename', 'clean.ply');
    await setField(page, 'voxel', 'voxel_size', '-0.5');
    const error = await page.textContent(
      '#stage-form .field[data-param="voxel_size"] .field-error',
    );
    check(
      (await page.$('#stage-form .field.invalid[data-param="voxel_size"]')) !== null &&
        error.includes('> 0'),
      `the invalid voxel size is flagged at its field ("${error}")`,
    );
    check((await page.$('.stage.invalid[data-tag="voxel"]')) !== null, 'and at its stage');
    await setField(page, 'voxel', 'voxel_size', '0.05');
    check(
      (await page.evaluate(() => document.body.dataset.validation)) === 'ok' &&
        (await page.$('#stage-form .field.invalid')) === null,
      'the fixed value validates',
    );

    await page.fill('#pipeline-path', 'built.json');
    await page.click('#run-pipeline');
    await page.waitForFunction(() => document.body.dataset.saved === 'built.json');
    await page.waitForFunction(
      () => ['ok', 'failed'].includes(document.getElementById('run-status').dataset.status),
      null,
      { timeout: 120000 },
    );
    check((await page.getAttribute('#run-status', 'data-status')) === 'ok', 'the run finished ok');
    const states = await page.$$eval('#stage-graph .stage', (s) =>
      s.map((e) => `${e.dataset.tag}:${e.dataset.history}`),
    );
    check(
      states.length === 4 && states.every((s) => s.endsWith(' done')),
      `every stage reached done in the canvas (${states.join(', ')})`,
    );
    check(fs.existsSync(path.join(ws, 'clean.ply')), 'the writer wrote clean.ply in the workspace');
    await page.click('.stage[data-tag="voxel"]');
    await page.waitForFunction(() => document.body.dataset.preview === 'voxel', null, {
      timeout: 60000,
    });
    const points = Number(await page.getAttribute('#status', 'data-points'));
    check(points > 0, `the voxel stage's preview loads (${points} points)`);
    await page.screenshot({ path: path.join(t.opts.artifacts, 'editor-run.png') });

    const saved = path.join(ws, 'built.json');
    const out = execFileSync(path.resolve(t.opts.cli), ['validate', saved], {
      cwd: ws,
      encoding: 'utf8',
    });
    check(out.includes('valid, 4 stages'), 'cloudforge validate accepts the saved pipeline');
    const built = await graphOf(page);

    await page.goto(server.printed);
    await page.waitForFunction(() => window.cloudforge && window.cloudforge.ready);
    await page.selectOption('#pipeline-list', 'built.json');
    await page.waitForFunction(() => document.querySelectorAll('#stage-graph .stage').length === 4);
    const reopened = await graphOf(page);
    check(
      JSON.stringify(reopened) === JSON.stringify(built),
      `the saved pipeline reopens as the same graph (${JSON.stringify(reopened)})`,
    );
    check((await page.$$('#stage-graph path.edge')).length === 3, 'with its three wires');
    await page.screenshot({ path: path.join(t.opts.artifacts, 'editor-reopened.png') });

    // A hand-written diamond (implicit chaining into a writer named by its file) opens laid out
    // left to right: the two branches in one column, the merge after them.
    fs.writeFileSync(
      path.join(ws, 'diamond.json'),
      JSON.stringify([
        { type: 'readers.pcd', tag: 'scan', filename: 'data/scan_00.pcd' },
        { type: 'filters.voxel', tag: 'coarse', inputs: 'scan', voxel_size: 0.2 },
        { type: 'filters.voxel', tag: 'fine', inputs: ['scan'], voxel_size: 0.05 },
        { type: 'filters.merge', tag: 'both', inputs: ['coarse', 'fine'] },
        'diamond.ply',
      ]),
    );
    await page.evaluate(() => window.cloudforge.editor.refreshLists());
    await page.selectOption('#pipeline-list', 'diamond.json');
    await page.waitForFunction(() => document.querySelectorAll('#stage-graph .stage').length === 5);
    const box = async (tag) => page.locator(`.stage[data-tag="${tag}"]`).boundingBox();
    const [scan, coarse, fine, both] = await Promise.all(
      ['scan', 'coarse', 'fine', 'both'].map(box),
    );
    check(
      coarse.x === fine.x && coarse.y !== fine.y && scan.x < coarse.x && both.x > coarse.x,
      'a diamond opens with its branches side by side in one layer',
    );
    check((await page.$$('#stage-graph path.edge')).length === 5, 'and its five wires');
    await page.waitForFunction(
      () => document.getElementById('editor-message').textContent === 'opened diamond.json',
    );
    check(
      (await page.evaluate(() => document.body.dataset.validation)) === 'ok',
      `the hand-written pipeline validates (${await page.textContent('#problems')})`,
    );
    await page.screenshot({ path: path.join(t.opts.artifacts, 'editor-diamond.png') });

    // The finished run reopens from the runs list, every stage done.
    const runId = await page.evaluate(() => window.cloudforge.editor.runs[0].id);
    await page.selectOption('#run-list', runId);
    await page.click('#reopen-run');
    await page.waitForFunction(
      () => document.getElementById('run-status').dataset.status === 'ok',
      null,
      { timeout: 60000 },
    );
    const reopenedRun = await page.$$eval('#stage-graph .stage', (s) =>
      s.map((e) => e.dataset.state),
    );
    check(
      reopenedRun.length === 4 && reopenedRun.every((s) => s === 'done'),
      `the finished run reopens (${reopenedRun.join(', ')})`,
    );
    await t.stop(server);
  } finally {
    fs.rmSync(ws, { recursive: true, force: true });
  }
});
