// End-to-end test of the dashboard (web/) in real headless Chromium: Debian's `chromium`
// driven by playwright-core (no downloaded browser build). Starts `pkbarrier serve` on a
// free port, loads /, measures the first render, runs the chapter V case through the form,
// checks that every panel's plot holds traces with data, checks the API's field message
// beside a bad field, cancels a long operation, runs the air3D capture-region case and an
// engagement (when the server has those kinds), the chapter VI (variable-velocity) case with
// its 5-D capture region sliced at the start speeds, and saves screenshots at 1280×800 and at a
// 390-px-wide viewport into build/test-artifacts/e2e/.
//
// Run: node --test tests/e2e/   (tools/test.sh does, after the Release ctest)
// Environment: PKB_BIN (default build/server/pkbarrier), PKB_CHROMIUM (/usr/bin/chromium),
// PKB_E2E_ARTIFACTS (build/test-artifacts/e2e), PKB_E2E_FIRST_RENDER_MS (1000).
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

import { closeAll, startServe, syntheticResults } from './support.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const bin = process.env.PKB_BIN || path.join(root, 'build/server/pkbarrier');
const browserPath = process.env.PKB_CHROMIUM || '/usr/bin/chromium';
const artifacts = process.env.PKB_E2E_ARTIFACTS || path.join(root, 'build/test-artifacts/e2e');
const firstRenderBudgetMs = Number(process.env.PKB_E2E_FIRST_RENDER_MS || 1000);
// Generous: the CI machine has 2 cores, shared with other builds.
const JOB_TIMEOUT_MS = 240_000;

let server, base, browser, page, kinds = [], dataDir;
const metrics = {};
const sseRequests = [];

/** The traces of plot `id`: [{type, name, n (points), ...}] read from the live Plotly div. */
function traces(id) {
  return page.evaluate((plotId) => {
    const gd = document.getElementById(plotId);
    const len = (a) => (a ? a.length : 0);
    return (gd.data || []).map((t) => ({
      type: t.type || 'scatter', name: t.name, visible: t.visible,
      nx: len(t.x), ny: len(t.y), nz: len(t.z), ni: len(t.i),
      finite: [t.x, t.y].every((a) => !a || Array.from(a).every((v) => Number.isFinite(v))),
      angles: t.marker && Array.isArray(t.marker.angle) ? t.marker.angle.length : 0,
      fill: t.fill,
    }));
  }, id);
}

/** Waits until the job rows of `kind` (newest first) reach a final state; returns it. */
async function jobState(kind, timeout = JOB_TIMEOUT_MS) {
  const row = page.locator(`#job-list li[data-kind="${kind}"]`).first();
  await row.waitFor({ timeout: 60_000 });  // a loaded 2-core CI machine can hold the page that long
  await page.waitForFunction((k) => {
    const li = document.querySelector(`#job-list li[data-kind="${k}"]`);
    return li && li.dataset.state;
  }, kind, { timeout, polling: 200 });
  return { state: await row.getAttribute('data-state'), text: await row.locator('.job-state').textContent() };
}

async function shot(name) {
  const file = path.join(artifacts, `${name}.png`);
  await page.screenshot({ path: file, fullPage: true });
  return file;
}


describe('dashboard', { timeout: 900_000 }, () => {
  before(async () => {
    assert.ok(fs.existsSync(bin), `no server binary at ${bin} (build first: tools/build.sh)`);
    assert.ok(fs.existsSync(browserPath), `no Chromium at ${browserPath} (tools/install_deps.sh installs Debian's chromium)`);
    fs.mkdirSync(artifacts, { recursive: true });
    // A data directory of its own (the durable store), so that no earlier run's operations are in it.
    dataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'pkb-e2e-'));
    ({ server, base } = await startServe(bin, { dataDir }));
    const doc = await (await fetch(`${base}/openapi.json`)).text();
    kinds = ['capture_region', 'simulate'].filter((k) => doc.includes(`"${k}"`));
    browser = await chromium.launch({
      executablePath: browserPath,
      // Headless Chromium gives WebGL through SwiftShader by itself (the 3-D panel); forcing
      // SwiftShader for everything (--use-angle=swiftshader) slowed the first paint by seconds.
      args: ['--no-sandbox'],
    });
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
    page = await context.newPage();
    page.setDefaultTimeout(30_000);
    page.on('pageerror', (e) => { metrics.pageErrors = (metrics.pageErrors || []).concat(String(e.stack || e)); });
    page.on('console', (m) => { if (m.type() === 'error') metrics.consoleErrors = (metrics.consoleErrors || []).concat(m.text()); });
    page.on('request', (r) => { if (r.url().endsWith('/events')) sseRequests.push(r.url()); });
  });

  after(async () => {
    await closeAll(browser, server);
    if (dataDir) fs.rmSync(dataDir, { recursive: true, force: true });
    fs.mkdirSync(artifacts, { recursive: true });
    fs.writeFileSync(path.join(artifacts, 'metrics.json'), JSON.stringify(metrics, null, 2));
    console.log(`e2e metrics: ${JSON.stringify(metrics)}`);
  });

  test('first render within budget, served by pkbarrier itself (Plotly from /web/, no CDN)', async () => {
    const external = [];
    // Each load in a fresh context (no HTTP cache, no code cache): what a first visit sees.
    // The browser's own first navigation (profile, renderer start-up) is not the page's:
    // about:blank first. The best of two cold loads, for a machine shared with builds.
    const measure = async () => {
      const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
      const p = await context.newPage();
      p.on('request', (r) => { if (!r.url().startsWith(base) && !/^(data|blob|about):/.test(r.url())) external.push(r.url()); });
      await p.goto('about:blank');
      await p.goto(`${base}/`, { waitUntil: 'load' });
      await p.waitForFunction(() => document.documentElement.dataset.ready === 'true');
      await p.waitForFunction(() => window.pkb.plotlyReady !== null, null, { timeout: 60_000 });
      const m = await p.evaluate(() => {
        const fcp = performance.getEntriesByName('first-contentful-paint')[0];
        return { ready_ms: Math.round(window.pkb.ready), fcp_ms: fcp ? Math.round(fcp.startTime) : null,
          plotly_loaded_ms: Math.round(window.pkb.plotlyReady),
          plotly: typeof window.Plotly === 'object' && typeof window.Plotly.react === 'function' };
      });
      await context.close();
      return m;
    };
    const loads = [await measure(), await measure()];
    const t = { ready_ms: Math.min(...loads.map((l) => l.ready_ms)), fcp_ms: Math.min(...loads.map((l) => l.fcp_ms ?? Infinity)),
      plotly: loads.every((l) => l.plotly) };
    Object.assign(metrics, { first_render: t, cold_loads: loads });
    await page.goto(`${base}/`, { waitUntil: 'load' });
    await page.waitForFunction(() => document.documentElement.dataset.ready === 'true');
    assert.ok(t.plotly, 'Plotly did not load from /web/plotly.min.js');
    assert.ok(t.ready_ms <= firstRenderBudgetMs, `first render (form usable) took ${t.ready_ms} ms > ${firstRenderBudgetMs} ms`);
    assert.ok(t.fcp_ms !== null && t.fcp_ms <= firstRenderBudgetMs, `first contentful paint at ${t.fcp_ms} ms > ${firstRenderBudgetMs} ms`);
    assert.deepEqual(external, [], 'the page must not load anything from another origin');
    assert.deepEqual(metrics.pageErrors || [], [], 'uncaught errors on the page');
  });

  test('the first view is the chapter V case, grid and all', async () => {
    // A fresh page: the form as a first visitor finds it, before any preset is clicked.
    const fresh = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    await fresh.goto(`${base}/`, { waitUntil: 'load' });
    await fresh.waitForFunction(() => document.documentElement.dataset.ready === 'true');
    const form = await fresh.evaluate(() => Object.fromEntries(['model', 'pursuer_speed', 'evader_speed', 'target_type',
      'target_delta', 'grid_x_min', 'grid_x_nodes', 'grid_y_nodes', 'grid_psi_nodes', 'horizon', 'start_x']
      .map((id) => [id, document.getElementById(id).value])));
    await fresh.close();
    assert.deepEqual(form, { model: 'constant_velocity', pursuer_speed: '850', evader_speed: '780', target_type: 'pk',
      target_delta: '2', grid_x_min: '-9000', grid_x_nodes: '41', grid_y_nodes: '61', grid_psi_nodes: '360',
      horizon: '40', start_x: '-9000' });
  });

  test('every form control has a label and the form is reachable by keyboard', async () => {
    const unlabeled = await page.evaluate(() => [...document.querySelectorAll('#game-form input, #game-form select')]
      .filter((el) => !el.closest('[hidden]') && el.labels.length === 0).map((el) => el.id));
    assert.deepEqual(unlabeled, []);
    await page.locator('#preset-air3d').focus();
    const seen = new Set();
    for (let i = 0; i < 40; i++) {
      await page.keyboard.press('Tab');
      seen.add(await page.evaluate(() => document.activeElement && document.activeElement.id));
    }
    for (const id of ['altitude_ft', 'pursuer_speed', 'pursuer_limit', 'evader_speed', 'target_type', 'target_pk']) {
      assert.ok(seen.has(id), `Tab does not reach #${id} (reached ${[...seen].join(', ')})`);
    }
  });

  test('chapter V case: every thesis panel has traces with data', async () => {
    await page.locator('#preset-chapter5').click();
    const t0 = Date.now();
    // Keyboard: Enter in a field submits the form (runs endpoints, trajectories, partition).
    await page.locator('#pursuer_speed').press('Enter');
    for (const kind of ['endpoints', 'trajectories', 'partition']) {
      const s = await jobState(kind);
      assert.equal(s.state, 'done', `${kind}: ${s.text}`);
    }
    metrics.chapter5_s = (Date.now() - t0) / 1000;
    // Drawn once the last result arrived.
    await page.waitForFunction(() => ['plot-loci', 'plot-trajectories', 'plot-partition', 'plot-projection']
      .every((id) => document.getElementById(id).data));
    assert.ok(sseRequests.length >= 1, 'progress was not read from an operation event stream');
    const bars = await page.$$eval('#job-list progress', (ps) => ps.map((p) => p.value));
    assert.ok(bars.every((v) => v === 1), `progress bars not full: ${bars}`);

    const loci = await traces('plot-loci');
    const lines = loci.filter((t) => t.name.startsWith('P_K'));
    assert.ok(lines.length >= 3, `loci: ${lines.length} locus traces`);
    assert.ok(lines.every((t) => t.nx > 1 && t.nx === t.ny && t.finite), 'loci: a locus trace without points');
    assert.ok(loci.find((t) => t.name.startsWith('end points')).nx > 0, 'loci: no end points of the game\'s target');

    const tr = await traces('plot-trajectories');
    const paths = tr.filter((t) => t.name.startsWith('ν') && !t.name.endsWith('heading'));
    assert.ok(paths.length >= 4, `trajectories: ${paths.length} paths`);
    assert.ok(paths.every((t) => t.nx > 10 && t.finite), 'trajectories: a path with too few samples');
    const arrows = tr.filter((t) => t.name.endsWith('heading'));
    assert.ok(arrows.length === paths.length && arrows.every((t) => t.nx > 0 && t.angles === t.nx), 'trajectories: heading arrows missing');
    const switches = tr.filter((t) => t.name.endsWith('switches'));
    assert.ok(switches.reduce((n, t) => n + t.nx, 0) > 0, 'trajectories: no switch points');

    const pa = await traces('plot-partition');
    const band = pa.find((t) => t.fill === 'tonexty');
    assert.ok(band && band.nx > 5, 'partition: no heading band on the p axis');
    assert.ok(pa.find((t) => t.name.startsWith('optimal paths crossing')).nx > 10, 'partition: no p-axis crossings');
    assert.ok(pa.find((t) => t.name.startsWith('dispersal')).nx === 1, 'partition: no dispersal point');
    const pr = await traces('plot-projection');
    assert.ok(pr.find((t) => t.name.startsWith('optimal paths inside')).nx > 10, 'projection: no p–q projection points');

    // The loci's long legend is a column beside the plot, not a block over the axis title.
    assert.equal(await page.evaluate(() => document.getElementById('plot-loci').layout.legend.orientation), 'v');
    // Each job row carries its result's message when there is one (the partition's notes).
    const message = await page.evaluate(() => window.pkb.results.partition.message);
    if (message) assert.ok((await jobState('partition')).text.includes(message), 'the partition row does not show its message');
    const rear = await page.evaluate(() => window.pkb.results.partition.p_axis.rear_p_ft);
    assert.ok(Math.abs(rear - -2323.26) < 5, `chapter V rear end of the p-axis interval: ${rear}`);
    await shot('chapter5-1280x800');
  });

  test('downloads: CSV and JSON carry the plotted data, PNG and SVG are images', async () => {
    const panel = page.locator('#panel-trajectories');
    const get = async (label) => {
      const [dl] = await Promise.all([page.waitForEvent('download'), panel.locator(`button[data-download="${label}"]`).click()]);
      const file = path.join(artifacts, dl.suggestedFilename());
      await dl.saveAs(file);
      return fs.readFileSync(file);
    };
    const csv = (await get('csv')).toString();
    assert.match(csv.split('\n')[0], /^trace,name,index,x,y,z/);
    assert.ok(csv.split('\n').length > 100, 'CSV has too few rows');
    const json = JSON.parse((await get('json')).toString());
    assert.ok(json.traces.some((t) => t.x && t.x.length > 10), 'JSON has no trace data');
    const png = await get('png');
    assert.deepEqual([...png.subarray(0, 4)], [0x89, 0x50, 0x4e, 0x47], 'PNG signature');
    const svg = (await get('svg')).toString();
    assert.match(svg, /<svg[\s>]/);
  });

  test('bad input: the API\'s field message appears beside the field', async () => {
    await page.locator('#pursuer_speed').fill('-850');
    await page.locator('#run-thesis').click();
    const msg = page.locator('#err-pursuer_speed');
    await msg.waitFor();
    // The same request straight to the API: its rule for that field is what the page shows.
    const request = await page.evaluate(() => ({ kind: 'partition', game: { model: 'constant_velocity', altitude_ft: 20000,
      pursuer: { speed_ft_s: -850 }, evader: { speed_ft_s: 780 }, target: { pk: 0.5555555555555556 } }, integration: { sample_spacing_s: 0.5 } }));
    const problem = await (await fetch(`${base}/v1/analyses`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(request) })).json();
    const rule = problem.errors.find((e) => e.field === '/game/pursuer/speed_ft_s').rule;
    const text = await msg.textContent();
    assert.ok(text.includes(rule), `beside the field: "${text}", API rule: "${rule}"`);
    assert.equal(await msg.getAttribute('role'), 'alert');
    assert.equal(await page.locator('#pursuer_speed').getAttribute('aria-invalid'), 'true');
    assert.match(await page.locator('#pursuer_speed').getAttribute('aria-describedby'), /err-pursuer_speed/);
    await shot('bad-input-1280x800');
    await page.locator('#pursuer_speed').fill('850');
  });

  test('cancel: a long operation stops and says so', async () => {
    // 180 ν values, 600 s each: several seconds of work (3.6 s from the CLI on a loaded
    // 2-core machine), cancelled from its row. Within the default result budget: the cost
    // model predicts 58 MB against 64 MB (31 MB measured); 400 ν (about 68 MB) is refused.
    const nu = Array.from({ length: 180 }, (_, i) => (-3 + i * (3 / 180)).toFixed(4)).join(', ');
    await page.locator('#traj_nu').fill(nu);
    await page.locator('#traj_horizon').fill('600');
    await page.locator('#sample_spacing').fill('10');
    const before = await page.locator('#job-list li[data-kind="trajectories"]').count();
    await page.locator('#run-thesis').click();
    await page.waitForFunction((n) => document.querySelectorAll('#job-list li[data-kind="trajectories"]').length > n, before);
    const row = page.locator('#job-list li[data-kind="trajectories"]').first();
    const cancel = row.locator('button');
    await page.waitForFunction(() => !document.querySelector('#job-list li[data-kind="trajectories"] button').disabled
      || document.querySelector('#job-list li[data-kind="trajectories"]').dataset.state);
    assert.equal(await row.getAttribute('data-state'), null, 'the long operation finished before it could be cancelled');
    await cancel.click();
    const s = await jobState('trajectories');
    assert.equal(s.state, 'cancelled', s.text);
    await page.locator('#preset-chapter5').click();
    await page.locator('#traj_nu').fill('-1.5, -0.5, -0.05');
    await page.locator('#traj_horizon').fill('12');
  });


  test('3-D and engagement panels on contract-shaped results (synthetic, 100,000 triangles)', async () => {
    // The answers of POST /v1/analyses for these two kinds are replaced by results of the
    // contract's shape: the panels' code is exercised, and timed at a known triangle count,
    // whatever the server's solver does. The real kinds run in the tests below.
    const { region, simulate } = syntheticResults(200, 250);
    await page.route('**/v1/analyses', async (route) => {
      const body = JSON.parse(route.request().postData() || '{}');
      const result = body.kind === 'capture_region' ? region : body.kind === 'simulate' ? simulate : null;
      if (!result) return route.fallback();
      return route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(result) });
    });
    try {
      await page.locator('#run-capture').click();
      assert.equal((await jobState('capture_region')).state, 'done');
      await page.waitForFunction(() => document.getElementById('plot-region').data && document.getElementById('plot-slice').data);
      const mesh = (await traces('plot-region')).find((t) => t.type === 'mesh3d');
      assert.ok(mesh && mesh.ni === 100_000, `3-D: mesh of ${mesh && mesh.ni} triangles`);
      const t0 = await page.evaluate(() => ({ region: window.pkb.drawTimes.region, triangles: window.pkb.triangleCount }));
      const name0 = await page.evaluate(() => document.getElementById('plot-slice').data[0].name);
      await page.locator('#slice-psi').focus();
      await page.keyboard.press('ArrowLeft');
      await page.waitForFunction((nm) => document.getElementById('plot-slice').data[0].name !== nm, name0);
      await page.waitForFunction(() => window.pkb.drawTimes.slice3d !== undefined, null, { timeout: 60_000 });
      // Rotating the camera (what a drag does) must stay quick with the mesh drawn.
      const rotate = await page.evaluate(async () => {
        const s = performance.now();
        await window.Plotly.relayout('plot-region', { 'scene.camera.eye': { x: 1.4, y: -1.4, z: 0.8 } });
        return performance.now() - s;
      });
      metrics.synthetic_3d = { triangles: t0.triangles, draw_ms: Math.round(t0.region),
        slice_2d_ms: Math.round(await page.evaluate(() => window.pkb.drawTimes.slice)),
        slice_3d_ms: Math.round(await page.evaluate(() => window.pkb.drawTimes.slice3d)), rotate_ms: Math.round(rotate) };
      assert.ok(metrics.synthetic_3d.slice_2d_ms < 1000, `the 2-D slice took ${metrics.synthetic_3d.slice_2d_ms} ms to follow the slider`);
      assert.ok(rotate < 1000, `a camera move took ${rotate} ms`);
      const band = (await traces('plot-partition')).find((t) => t.name === 'capture headings (level set)');
      assert.ok(band && band.nx === 31, 'Fig 9: no level-set heading band');
      await shot('synthetic-region-1280x800');

      await page.locator('#run-simulate').click();
      assert.equal((await jobState('simulate')).state, 'done');
      await page.waitForFunction(() => window.pkb.animationDone === true, null, { timeout: 30_000 });
      const eng = await traces('plot-engagement');
      assert.equal(eng.filter((t) => t.name.endsWith('path') && t.nx === 401).length, 2, 'engagement: two paths of 401 samples');
      const end = await page.evaluate(() => document.getElementById('plot-engagement').data[2].x[0]);
      assert.equal(end, simulate.trajectory.earth.pursuer.x_ft.at(-1), 'the animation did not reach the end');
      assert.match(await page.locator('#engagement-note').textContent(), /Captured at t = 20\.00 s/);
    } finally {
      await page.unroute('**/v1/analyses');
      await page.evaluate(() => { delete window.pkb.results.capture_region; delete window.pkb.results.simulate; window.pkb.animationDone = false; });
    }
  });

  test('capture region (air3D): isosurface and movable slice', async (t) => {
    if (!kinds.includes('capture_region')) return t.skip('this server has no capture_region kind yet');
    await page.locator('#preset-air3d').click();
    await page.locator('#run-capture').click();
    const s = await jobState('capture_region');
    assert.equal(s.state, 'done', s.text);
    assert.match(s.text, /converged/, `the job row shows the result's message: ${s.text}`);
    await page.waitForFunction(() => document.getElementById('plot-region').data);
    // No slice is labelled −0.0°: every slider position's label.
    const labels = await page.evaluate(() => {
      const slider = document.getElementById('slice-psi');
      const out = [];
      for (let k = Number(slider.min); k <= Number(slider.max); ++k) {
        slider.value = String(k);
        slider.dispatchEvent(new Event('input'));
        out.push(document.getElementById('slice-psi-value').textContent);
      }
      slider.value = slider.min;
      slider.dispatchEvent(new Event('input'));
      return out;
    });
    assert.ok(labels.length > 0 && labels.every((l) => !/^[-−]0\.0°$/.test(l)), `slice labels: ${labels.join(' ')}`);
    const region = await traces('plot-region');
    const mesh = region.find((t) => t.type === 'mesh3d');
    assert.ok(mesh && mesh.nx > 3 && mesh.ni > 1, `3-D: no isosurface mesh (${JSON.stringify(region)})`);
    const surface = region.find((t) => t.type === 'surface');
    assert.ok(surface && surface.nz > 1, '3-D: no ψ slice');
    metrics.air3d_triangles = await page.evaluate(() => window.pkb.triangleCount);
    assert.ok((await traces('plot-slice')).some((t) => t.type === 'heatmap' && t.nz > 1), 'no 2-D ψ slice');
    // Keyboard on the slider moves the slice: the 2-D map at once, the 3-D plane when it rests.
    const map0 = await page.evaluate(() => { delete window.pkb.drawTimes.slice3d; return document.getElementById('plot-slice').data[0].name; });
    await page.locator('#slice-psi').focus();
    await page.keyboard.press('ArrowRight');
    await page.waitForFunction((n) => document.getElementById('plot-slice').data[0].name !== n, map0);
    await page.waitForFunction(() => window.pkb.drawTimes.slice3d !== undefined, null, { timeout: 60_000 });
    metrics.air3d_slice_2d_ms = await page.evaluate(() => window.pkb.drawTimes.slice);
    metrics.air3d_slice_3d_ms = await page.evaluate(() => window.pkb.drawTimes.slice3d);
    metrics.air3d_region_draw_ms = await page.evaluate(() => window.pkb.drawTimes.region);
    // The level set's q = 0 slice and projection join the Fig 9 and Fig 10 panels.
    assert.ok((await traces('plot-partition')).some((t) => t.type === 'contour' && t.nz > 1), 'Fig 9: no level-set slice');
    assert.ok((await traces('plot-projection')).some((t) => t.type === 'contour' && t.nz > 1), 'Fig 10: no level-set projection');
    await shot('capture-region-1280x800');
  });


  test('capture region (chapter V grid): the 3-D panel stays interactive', async (t) => {
    if (!kinds.includes('capture_region')) return t.skip('this server has no capture_region kind yet');
    if (process.env.PKB_E2E_CHAPTER5_REGION === '0') return t.skip('PKB_E2E_CHAPTER5_REGION=0');
    await page.locator('#preset-chapter5').click();
    const t0 = Date.now();
    await page.locator('#run-capture').click();
    const s = await jobState('capture_region', 1_200_000);
    assert.equal(s.state, 'done', s.text);
    metrics.chapter5_region_s = (Date.now() - t0) / 1000;
    await page.waitForFunction(() => document.getElementById('plot-region').data && window.pkb.drawTimes.region !== undefined);
    const mesh = (await traces('plot-region')).find((tr) => tr.type === 'mesh3d');
    assert.ok(mesh && mesh.ni > 100, `chapter V: isosurface of ${mesh && mesh.ni} triangles`);
    // Fig 9 keeps the partition's ψ scale when the region's q = 0 slice (ψ over ±180°) joins it.
    const psiRange = await page.evaluate(() => document.getElementById('plot-partition').layout.yaxis.range);
    assert.ok(psiRange && psiRange[1] - psiRange[0] < 300, `Fig 9 ψ axis: ${JSON.stringify(psiRange)}`);
    await page.evaluate(() => { delete window.pkb.drawTimes.slice3d; });
    const name0 = await page.evaluate(() => document.getElementById('plot-slice').data[0].name);
    await page.locator('#slice-psi').focus();
    await page.keyboard.press('ArrowRight');
    await page.waitForFunction((nm) => document.getElementById('plot-slice').data[0].name !== nm, name0);
    await page.waitForFunction(() => window.pkb.drawTimes.slice3d !== undefined, null, { timeout: 60_000 });
    const rotate = await page.evaluate(async () => {
      const st = performance.now();
      await window.Plotly.relayout('plot-region', { 'scene.camera.eye': { x: 1.4, y: -1.4, z: 0.8 } });
      return performance.now() - st;
    });
    metrics.chapter5_3d = { triangles: await page.evaluate(() => window.pkb.triangleCount),
      draw_ms: Math.round(await page.evaluate(() => window.pkb.drawTimes.region)),
      slice_2d_ms: Math.round(await page.evaluate(() => window.pkb.drawTimes.slice)),
      slice_3d_ms: Math.round(await page.evaluate(() => window.pkb.drawTimes.slice3d)), rotate_ms: Math.round(rotate) };
    assert.ok(metrics.chapter5_3d.slice_2d_ms < 1000, `the 2-D slice took ${metrics.chapter5_3d.slice_2d_ms} ms`);
    assert.ok(rotate < 1000, `a camera move took ${rotate} ms`);
    await shot('chapter5-region-1280x800');
  });

  test('engagement (simulate): animated paths', async (t) => {
    if (!kinds.includes('simulate')) return t.skip('this server has no simulate kind yet');
    await page.locator('#preset-air3d').click();
    await page.locator('#strategy_evader').selectOption('straight');
    await page.locator('#run-simulate').click();
    const s = await jobState('simulate');
    assert.equal(s.state, 'done', s.text);
    await page.waitForFunction(() => window.pkb.animationDone === true, null, { timeout: 30_000 });
    const eng = await traces('plot-engagement');
    const paths = eng.filter((t) => t.name.endsWith('path'));
    assert.ok(paths.length === 2 && paths.every((t) => t.nx >= 2 && t.finite), `engagement: paths without data ${JSON.stringify(paths)}`);
    const last = await page.evaluate(() => {
      const gd = document.getElementById('plot-engagement');
      const e = window.pkb.results.simulate.trajectory.earth;
      return { marker: gd.data[2].x[0], end: e.pursuer.x_ft.at(-1) };
    });
    assert.equal(last.marker, last.end, 'the animation did not reach the end of the engagement');
    await shot('engagement-1280x800');
  });

  test('chapter VI (variable velocity): thesis panels and the 5-D capture region at the start speeds', async () => {
    await page.locator('#preset-chapter6').click();
    assert.equal(await page.locator('#model').inputValue(), 'variable_velocity');
    assert.ok(await page.locator('#grid_pv_min').isVisible(), 'the speed axes are not shown for variable velocity');
    await page.locator('#pursuer_speed').press('Enter');
    for (const kind of ['endpoints', 'partition']) {
      const s = await jobState(kind);
      assert.equal(s.state, 'done', `${kind}: ${s.text}`);
    }
    // Of each ν's two end points one flies P to Mach 0.9 within the horizon: the kind says so
    // (out_of_domain, with the reason) and the panel draws the trajectories that stay valid.
    const traj = await jobState('trajectories');
    assert.ok(['done', 'out_of_domain'].includes(traj.state), `trajectories: ${traj.text}`);
    if (traj.state === 'out_of_domain') assert.match(traj.text, /Mach/);
    await page.waitForFunction(() => window.pkb.results.partition && window.pkb.results.partition.model === 'variable_velocity' &&
      window.pkb.results.trajectories && window.pkb.results.trajectories.model === 'variable_velocity');
    // The VV partition has no x_DS-bounded interval (docs/VARIABLE_VELOCITY.md §5b): all its
    // crossings are drawn.
    const vvPartition = await page.evaluate(() => window.pkb.results.partition.p_axis);
    assert.equal(vvPartition.interval_bounded_by_x_ds, false);
    await page.waitForFunction(() => document.getElementById('plot-partition').data);
    const crossingsDrawn = (await traces('plot-partition')).find((t) => t.name.startsWith('optimal paths crossing')).nx;
    assert.equal(crossingsDrawn, vvPartition.crossings.length, 'VV partition: not every crossing is drawn');
    assert.ok(crossingsDrawn > 10, `VV partition: ${crossingsDrawn} crossings`);
    assert.ok(!(await traces('plot-partition')).some((t) => t.name === 'capture headings (thesis partition)'),
      'VV partition: a heading band is drawn where none is claimed');
    const tr = (await traces('plot-trajectories')).filter((t) => t.name.startsWith('ν') && !t.name.endsWith('heading'));
    assert.ok(tr.length >= 2 && tr.every((t) => t.nx > 2 && t.finite), 'VV trajectories: paths without data');
    // A coarse 5-D grid (the preset's default grid takes minutes on two cores).
    for (const [id, v] of Object.entries({ grid_x_nodes: 11, grid_y_nodes: 13, grid_psi_nodes: 19, horizon: 4,
      grid_pv_min: 700, grid_pv_max: 930, grid_pv_nodes: 5, grid_ev_min: 650, grid_ev_max: 900, grid_ev_nodes: 5 })) {
      await page.locator(`#${id}`).fill(String(v));
    }
    await page.evaluate(() => { delete window.pkb.drawTimes.region; delete window.pkb.drawTimes.slice; });
    await page.locator('#run-capture').click();
    const s = await jobState('capture_region');
    assert.equal(s.state, 'done', s.text);
    await page.waitForFunction(() => window.pkb.results.capture_region && window.pkb.results.capture_region.slice_speeds &&
      window.pkb.drawTimes.slice !== undefined);
    const region = await page.evaluate(() => window.pkb.results.capture_region);
    assert.equal(region.model, 'variable_velocity');
    assert.equal(region.values.count, 5 * 5 * 11 * 13 * 19);
    const mesh = (await traces('plot-region')).find((t) => t.type === 'mesh3d');
    assert.ok(mesh && mesh.ni > 10, 'VV: no isosurface');
    // The slider starts at ψ = 0 (the middle of [−90°, 90°]); the 2-D map there is the dashboard's
    // own slice of the 5-D values at the start speeds. Its q = 0 row must be the API's q = 0
    // slice at ψ = 0 (rounded to 0.001 ft; float32 values of up to ~1e4 ft: 0.05 ft).
    const cmp = await page.evaluate(() => {
      const r = window.pkb.results.capture_region;
      const gd = document.getElementById('plot-slice');
      const heat = gd.data.find((t) => t.type === 'heatmap');
      const jq = heat.y.findIndex((q) => Math.abs(q) < 1e-6);
      const kpsi = r.slices.q0.psi_rad.findIndex((v) => Math.abs(v) < 1e-9);
      const ours = heat.z[jq], api = r.slices.q0.value[kpsi];
      return { n: ours.length, m: api.length, worst: Math.max(...ours.map((v, i) => Math.abs(v - api[i]))) };
    });
    assert.equal(cmp.n, cmp.m);
    assert.ok(cmp.worst < 0.05, `the dashboard's 5-D slice differs from the API's by ${cmp.worst} ft`);
    assert.match(await page.locator('#region-note').textContent(), /start speeds V_p 850, V_e 780/);
    await shot('chapter6-region-1280x800');
    // Back to the chapter V preset: the model and the 3-D grid return.
    await page.locator('#preset-chapter5').click();
    assert.equal(await page.locator('#model').inputValue(), 'constant_velocity');
    assert.equal(await page.locator('#grid_psi_min').inputValue(), '');
    assert.ok(!(await page.locator('#grid_pv_min').isVisible()), 'the speed axes are shown for constant velocity');
  });

  test('narrow screen (390 px): one column, no horizontal scroll', async () => {
    await page.setViewportSize({ width: 390, height: 844 });
    await page.waitForTimeout(500);  // Plotly's responsive resize
    const widths = await page.evaluate(() => ({ scroll: document.documentElement.scrollWidth, client: document.documentElement.clientWidth,
      plot: document.getElementById('plot-loci').getBoundingClientRect().width }));
    assert.ok(widths.scroll <= widths.client + 1, `horizontal overflow at 390 px: ${JSON.stringify(widths)}`);
    assert.ok(widths.plot > 300, `plots not full width at 390 px: ${JSON.stringify(widths)}`);
    await shot('narrow-390');
    await page.setViewportSize({ width: 1280, height: 800 });
    assert.deepEqual(metrics.pageErrors || [], [], 'uncaught errors on the page');
  });
});
