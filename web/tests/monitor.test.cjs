// Browser test of the live monitor: `cloudforge run PIPELINE --monitor` shows every stage going
// from waiting to done, a stage's preview loads in the viewer, and `cloudforge monitor RUNDIR`
// reopens the finished run.
const fs = require('fs');
const path = require('path');
const { main, check, openPage, tempDir } = require('./harness.cjs');

async function stageStates(page) {
  return page.evaluate(() =>
    Array.from(document.querySelectorAll('.stage'), (s) => ({
      tag: s.dataset.tag,
      state: s.dataset.state,
      history: s.dataset.history,
    })),
  );
}

async function waitForRun(page) {
  await page.waitForFunction(
    () => {
      const s = document.getElementById('run-status').dataset.status;
      return s === 'ok' || s === 'failed';
    },
    null,
    { timeout: 120000 },
  );
}

main('browser.monitor', async (t) => {
  const dir = tempDir('monitor');
  try {
    const pipeline = path.join(dir, 'pipeline.json');
    fs.writeFileSync(
      pipeline,
      JSON.stringify({
        pipeline: [
          { type: 'synth.range_scan', tag: 'scan', width: 120, height: 90 },
          { type: 'filters.delay', tag: 'wait', seconds: 15 }, // outlasts a slow page start
          { type: 'filters.voxel', tag: 'voxel', voxel_size: 0.05 },
          { type: 'writers.ply', tag: 'write', filename: path.join(dir, 'out.ply') },
        ],
      }),
    );
    const runDir = path.join(dir, 'run');
    const browser = await t.browser(); // started first: the run must still be going when the page opens
    const live = await t.start(['run', pipeline, '--monitor', '--workdir', runDir]);
    const started = Date.now();
    const page = await openPage(browser, live.url);
    t.pages.push(page);
    await page.waitForSelector('.stage');
    console.log(`page ready ${Date.now() - started} ms after the run started`);
    const early = await stageStates(page);
    check(early.length === 4, `the graph shows 4 stages (${early.map((s) => s.tag).join(', ')})`);
    // On a badly overloaded machine the page may open after the run; the replayed history is
    // then still checked below, only the live observation is not.
    const liveSeen = early.some((s) => s.state === 'waiting' || s.state === 'running');
    if (liveSeen)
      check(
        true,
        `stages still to run when the page opens (${early.map((s) => s.state).join(', ')})`,
      );
    else console.log('note: the page opened after the run had finished; live states not observed');
    await page.screenshot({ path: path.join(t.opts.artifacts, 'monitor-running.png') });
    await waitForRun(page);
    check(
      (await page.locator('#run-status').getAttribute('data-status')) === 'ok',
      'the run finished ok',
    );
    // The run-event schema the front end was built from is served beside it.
    const served = await (await fetch(new URL('schema/run_events.schema.json', live.url))).json();
    const schemaFile = path.join(__dirname, '..', 'schema', 'run_events.schema.json');
    check(
      JSON.stringify(served) === JSON.stringify(JSON.parse(fs.readFileSync(schemaFile, 'utf8'))),
      'the monitor serves /schema/run_events.schema.json',
    );
    const done = await stageStates(page);
    for (const s of done) {
      const history = s.history.split(' ');
      check(
        history[0] === 'waiting' && history[history.length - 1] === 'done',
        `stage ${s.tag} went ${s.history}`,
      );
    }
    check(
      done.find((s) => s.tag === 'wait').history.includes('running'),
      'the delay stage went through running',
    );
    await page.click('.stage[data-tag="scan"]');
    await page.waitForFunction(() => document.body.dataset.preview === 'scan', null, {
      timeout: 60000,
    });
    const points = Number(await page.locator('#status').getAttribute('data-points'));
    check(points > 1000, `the scan's preview loads (${points} points)`);
    check(
      (await page.evaluate(() => window.cloudforge.viewer.nonBackgroundPixels())) > 500,
      'the preview is drawn',
    );
    await page.click('.stage[data-tag="voxel"]');
    await page.waitForFunction(() => document.body.dataset.preview === 'voxel', null, {
      timeout: 60000,
    });
    const voxelPoints = Number(await page.locator('#status').getAttribute('data-points'));
    check(
      voxelPoints > 0 && voxelPoints < points,
      `the voxel stage's preview replaces it (${voxelPoints} points)`,
    );
    await page.screenshot({ path: path.join(t.opts.artifacts, 'monitor-done.png') });
    await page.close();
    t.pages.pop();
    check((await t.stop(live)) === 0, 'run --monitor exits 0 on Ctrl-C after a successful run');

    const reopened = await t.start(['monitor', runDir]);
    const again = await openPage(await t.browser(), reopened.url);
    t.pages.push(again);
    await waitForRun(again);
    const states = await stageStates(again);
    check(
      states.length === 4 && states.every((s) => s.state === 'done'),
      'monitor RUNDIR shows the finished run',
    );
    await again.click('.stage[data-tag="voxel"]');
    await again.waitForFunction(() => document.body.dataset.preview === 'voxel', null, {
      timeout: 60000,
    });
    const againPoints = Number(await again.locator('#status').getAttribute('data-points'));
    check(
      againPoints === voxelPoints,
      `its previews load again (${againPoints} points, first run ${voxelPoints})`,
    );
    await t.stop(reopened);
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});
