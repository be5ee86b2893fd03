// End-to-end test of the dashboard's compare and study views (issue 15, README "Dashboard"),
// in real headless Chromium against `pkbarrier serve`, as dashboard.test.mjs: two
// configurations of the chapter V game on a coarse grid — one run from the form, one made of
// finished operations added by id — overlaid on the p-axis partition, the p–q projection,
// the ψ = 0 slice and the outline at a chosen ψ, with the figures of merit (the documents'
// `summary`) and their differences in the table; then a parameter sweep run as a batch
// from the study view (one axis a range from:to:step), drawn as a figure of merit against the swept parameter with one
// curve per value of the second (GET /v1/batches/{id}/summary), and the same batch loaded
// again by its id. Screenshots in build/test-artifacts/e2e/ (compare-*.png, study-*.png).
//
// Run: node --test tests/e2e/   (tools/test.sh does). Environment as dashboard.test.mjs.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

import { closeAll, startServe } from './support.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const bin = process.env.PKB_BIN || path.join(root, 'build/server/pkbarrier');
const browserPath = process.env.PKB_CHROMIUM || '/usr/bin/chromium';
const artifacts = process.env.PKB_E2E_ARTIFACTS || path.join(root, 'build/test-artifacts/e2e');
// Generous: the CI machine has 2 cores, shared with other builds.
const JOB_TIMEOUT_MS = 240_000;

let server, base, browser, page, dataDir;
const pageErrors = [];

// The chapter V game on a coarse grid (about a second of level-set work on one core).
const GAME = (evader) => ({ model: 'constant_velocity', altitude_ft: 20000, pursuer: { speed_ft_s: 850 },
  evader: { speed_ft_s: evader }, target: { pk: 0.5555555555555556 } });
const COARSE = { grid_x_nodes: 21, grid_y_nodes: 31, grid_psi_nodes: 72 };

/** The traces of plot `id`: [{type, name, nx, nz}]. */
function traces(id) {
  return page.evaluate((plotId) => (document.getElementById(plotId).data || []).map((t) => ({
    type: t.type || 'scatter', name: t.name, nx: t.x ? t.x.length : 0, nz: t.z ? t.z.length : 0,
    y: t.type === 'scatter' || !t.type ? Array.from(t.y || []) : undefined,
  })), id);
}

async function shot(name) {
  await page.screenshot({ path: path.join(artifacts, `${name}.png`), fullPage: true });
}

/** POSTs a request to the API (202: an operation) and waits for it to finish; returns its id. */
async function finishedOperation(request) {
  const res = await fetch(`${base}/v1/analyses`, { method: 'POST', headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify(request) });
  const op = await res.json();
  assert.equal(res.status, 202, JSON.stringify(op));
  for (let o = op; ;) {
    if (o.done) { assert.equal(o.metadata.state, 'succeeded', JSON.stringify(o.error)); break; }
    o = await (await fetch(`${base}/v1/${op.name}?wait=30s`)).json();
  }
  return op.name.replace(/^operations\//, '');
}

describe('dashboard: compare and study views', { timeout: 900_000 }, () => {
  before(async () => {
    assert.ok(fs.existsSync(bin), `no server binary at ${bin} (build first: tools/build.sh)`);
    fs.mkdirSync(artifacts, { recursive: true });
    dataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'pkb-e2e-compare-'));
    ({ server, base } = await startServe(bin, { dataDir }));
    browser = await chromium.launch({ executablePath: browserPath, args: ['--no-sandbox'] });
    page = await (await browser.newContext({ viewport: { width: 1280, height: 800 } })).newPage();
    page.setDefaultTimeout(60_000);
    page.on('pageerror', (e) => pageErrors.push(String(e.stack || e)));
    await page.goto(`${base}/#compare`);
    await page.waitForFunction(() => document.documentElement.dataset.ready === 'true');
  });

  after(async () => {
    await closeAll(browser, server);
    if (dataDir) fs.rmSync(dataDir, { recursive: true, force: true });
  });

  test('compare: two configurations overlaid, with their figures of merit and differences', async () => {
    assert.equal(await page.locator('#view-compare').isVisible(), true, '#compare does not open the compare view');
    assert.equal(await page.locator('#view-analyses').isVisible(), false);
    // Every control of the view has a label.
    const unlabeled = await page.evaluate(() => [...document.querySelectorAll('#view-compare input, #view-compare select, #view-study input, #view-study select')]
      .filter((el) => el.labels.length === 0).map((el) => el.id));
    assert.deepEqual(unlabeled, []);

    // A: the form's configuration (E 780 ft/s), its capture region and partition run as operations.
    for (const [id, v] of Object.entries(COARSE)) await page.locator(`#${id}`).fill(String(v));
    await page.locator('#compare-label').fill('E 780');
    await page.locator('#compare-add-form').click();
    await page.waitForFunction(() => window.pkb.compare.configs.length === 1, null, { timeout: JOB_TIMEOUT_MS, polling: 200 });
    const a = await page.evaluate(() => Object.fromEntries(Object.entries(window.pkb.compare.configs[0].docs).map(([k, d]) => [k, d.status])));
    assert.deepEqual(a, { capture_region: 'ok', partition: 'ok' });

    // B: finished operations of E 800 ft/s, added by id: the capture region typed (without
    // values: its outline exists at ψ = 0 only), the partition chosen from the service's list.
    const regionId = await finishedOperation({ kind: 'capture_region', game: GAME(800),
      grid: { x_ft: { min: -9000, max: -1000, nodes: 21 }, y_ft: { min: -6000, max: 6000, nodes: 31 }, psi_nodes: 72 }, horizon_s: 40 });
    const partitionId = await finishedOperation({ kind: 'partition', game: GAME(800), integration: { sample_spacing_s: 0.5 } });
    await page.locator('#compare-ids').fill(regionId);
    await page.locator('#compare-refresh').click();
    await page.waitForFunction((id) => [...document.querySelectorAll('#compare-operations option')].some((o) => o.value === id), partitionId);
    await page.locator('#compare-operations').selectOption(partitionId);
    assert.equal(await page.locator('#compare-ids').inputValue(), `${regionId}, ${partitionId}`);
    // B's label holds Plotly's pseudo-HTML: the legends must show it as typed, not as italics.
    await page.locator('#compare-label').fill('E 800 <i>');
    await page.locator('#compare-add-ids').click();
    await page.waitForFunction(() => window.pkb.compare.configs.length === 2, null, { polling: 200 });
    assert.equal(await page.locator('#compare-errors').textContent(), '');
    assert.equal(await page.locator('#compare-list li').count(), 2);
    assert.match(await page.locator('#compare-list li').nth(1).textContent(), new RegExp(`E 800 <i>.*capture_region ${regionId}`));

    // Overlaid: each figure has both configurations' traces, with data.
    await page.waitForFunction(() => window.pkb.compare.drawn > 0 && document.getElementById('plot-compare-outline').data
      && document.getElementById('plot-compare-outline').data.length === 2);
    // Trace names carry the label escaped for Plotly (&lt; …), written out here by hand.
    for (const label of ['E 780', 'E 800 &lt;i&gt;']) {
      const pa = await traces('plot-compare-partition');
      assert.ok(pa.some((t) => t.name === `${label}: capture headings (thesis partition)` && t.nx > 5), `partition: no thesis band of ${label}`);
      assert.ok(pa.some((t) => t.name === `${label}: level set V = 0 at q = 0` && t.nz > 5), `partition: no level-set line of ${label}`);
      const pr = await traces('plot-compare-projection');
      assert.ok(pr.some((t) => t.name === `${label}: optimal paths inside (thesis)` && t.nx > 10), `projection: no thesis region of ${label}`);
      assert.ok(pr.some((t) => t.name === `${label}: min over ψ of V = 0 (level set)` && t.nz > 5), `projection: no level set of ${label}`);
      const s0 = await traces('plot-compare-slice0');
      assert.ok(s0.some((t) => t.name === `${label}: V = 0 at ψ = 0.0°` && t.nz > 5), `ψ = 0: no outline of ${label}`);
    }
    // The chosen ψ: A (with every ψ slice) at 30°, B at its only slice, and the note says so.
    await page.locator('#compare-psi').fill('30');
    await page.locator('#compare-psi').dispatchEvent('input');
    await page.waitForFunction(() => document.getElementById('plot-compare-outline').data[0].name.endsWith('30.0°'));
    const outline = (await traces('plot-compare-outline')).map((t) => t.name);
    assert.deepEqual(outline, ['E 780: V = 0 at ψ = 30.0°', 'E 800 &lt;i&gt;: V = 0 at ψ = 0.0°']);
    assert.match(await page.locator('#compare-outline-note').textContent(), /E 800 <i>: nearest slice .* ψ = 0\.0°/);
    // What the reader sees: the legend's text is the label as typed.
    const legend = await page.evaluate(() => [...document.querySelectorAll('#plot-compare-outline .legendtext')].map((t) => t.textContent));
    assert.deepEqual(legend, ['E 780: V = 0 at ψ = 30.0°', 'E 800 <i>: V = 0 at ψ = 0.0°']);
    assert.equal(await page.locator('#compare-psi-value').textContent(), '30.0°');

    // The figures of merit: the documents' own summary values, and B − A.
    const docs = await page.evaluate(() => window.pkb.compare.configs.map((c) => ({
      region: c.docs.capture_region.summary, partition: c.docs.partition.summary })));
    assert.ok(docs.every((d) => d.region && d.partition), 'a document without its summary');
    const cell = (key, config, diff = false) => page.locator(`#compare-table tr[data-key="${key}"] td[data-config="${config}"]${diff ? '[data-difference]' : ':not([data-difference])'}`).textContent();
    for (const [kind, src] of [['capture_region', 'region'], ['partition', 'partition']]) {
      for (const field of ['rear_p_ft', 'front_p_ft', 'pq_area_ft2']) {
        const va = docs[0][src][field], vb = docs[1][src][field];
        assert.equal(typeof va, 'number', `${kind} ${field} of A: ${va}`);
        assert.equal(await cell(`${kind}|${field}`, 0), String(Number(va.toPrecision(6))), `${kind} ${field} of A`);
        assert.equal(await cell(`${kind}|${field}`, 1), String(Number(vb.toPrecision(6))), `${kind} ${field} of B`);
        const d = await cell(`${kind}|${field}`, 1, true);
        assert.match(d, /^[+−±][0-9.e+-]+/, `${kind} ${field}: difference "${d}"`);
        if (va !== vb) assert.equal(d.startsWith('+'), vb > va, `${kind} ${field}: sign of "${d}" for ${vb} − ${va}`);
      }
    }
    assert.equal(await cell('capture_region|capture_volume_ft2_rad', 0), String(Number(docs[0].region.capture_volume_ft2_rad.toPrecision(6))));
    assert.equal(await cell('partition|x_ds_p_ft', 1), String(Number(docs[1].partition.x_ds_p_ft.toPrecision(6))));
    // The partition's x_DS moves with the evader's speed: the difference is not zero.
    assert.notEqual(docs[0].partition.x_ds_p_ft, docs[1].partition.x_ds_p_ft);
    // Differences against B instead.
    await page.locator('#compare-reference').selectOption('1');
    await page.waitForFunction(() => document.querySelector('#compare-table thead').textContent.includes('E 780 − E 800 <i>'));
    await page.locator('#compare-reference').selectOption('0');
    await page.waitForFunction(() => document.querySelector('#compare-table thead').textContent.includes('E 800 <i> − E 780'));
    await shot('compare-1280x800');

    // A result hash reads /v1/results/{hash}: a third configuration, removed again; an unknown
    // id is refused with the API's reason.
    const hash = (await (await fetch(`${base}/v1/operations/${regionId}`)).json()).metadata.result_hash;
    await page.locator('#compare-ids').fill(hash);
    await page.locator('#compare-add-ids').click();
    await page.waitForFunction(() => window.pkb.compare.configs.length === 3);
    assert.equal(await page.evaluate(() => window.pkb.compare.configs[2].docs.capture_region.summary.rear_p_ft), docs[1].region.rear_p_ft);
    await page.locator('#compare-list li').nth(2).getByRole('button', { name: 'Remove configuration C' }).click();
    await page.waitForFunction(() => window.pkb.compare.configs.length === 2 && document.getElementById('plot-compare-outline').data.length === 2);
    await page.locator('#compare-ids').fill('no-such-operation');
    await page.locator('#compare-add-ids').click();
    await page.waitForFunction(() => document.getElementById('compare-errors').textContent !== '');
    assert.match(await page.locator('#compare-errors').textContent(), /^no-such-operation: /);
    assert.equal(await page.evaluate(() => window.pkb.compare.configs.length), 2);

    // Narrow screen: one column, no horizontal scroll.
    await page.setViewportSize({ width: 390, height: 844 });
    await page.waitForTimeout(500);  // Plotly's responsive resize
    const w = await page.evaluate(() => ({ scroll: document.documentElement.scrollWidth, client: document.documentElement.clientWidth }));
    assert.ok(w.scroll <= w.client + 1, `horizontal overflow at 390 px: ${JSON.stringify(w)}`);
    await shot('compare-narrow-390');
    await page.setViewportSize({ width: 1280, height: 800 });
    assert.deepEqual(pageErrors, [], 'uncaught errors on the page');
  });

  // Reads GET /v1/batches/{id}/summary (the batch's figures of merit, api/README.md).
  test('study: a figure of merit against a swept parameter from a finished batch', async () => {
    await page.locator('#view-link-study').click();
    await page.waitForFunction(() => !document.getElementById('view-study').hidden);
    // The form's chapter V partition swept over E's speed (3 values) × P's speed (2): 6 items.
    await page.locator('#preset-chapter5').click();
    await page.locator('#study-kind').selectOption('partition');
    await page.locator('#study-p1').fill('/game/evader/speed_ft_s');
    await page.locator('#study-v1').fill('760:800:20');  // the API's range {from, to, step}
    await page.locator('#study-p2').fill('/game/pursuer/speed_ft_s');
    await page.locator('#study-v2').fill('850, 900');
    await page.locator('#study-run').click();
    await page.waitForFunction(() => window.pkb.study.drawn > 0 || document.getElementById('study-errors').textContent,
      null, { timeout: JOB_TIMEOUT_MS, polling: 200 });
    assert.equal(await page.locator('#study-errors').textContent(), '');
    const batch = await page.locator('#study-batch').inputValue();
    assert.match(batch, /^batches\//);
    const doc = await (await fetch(`${base}/v1/${batch}/summary`)).json();
    assert.equal(doc.rows.length, 6);
    assert.deepEqual(doc.pointers, ['/game/evader/speed_ft_s', '/game/pursuer/speed_ft_s']);
    // The figures to choose from: the batch's figure columns that its rows have (a partition
    // has no capture volume or time to capture).
    const options = await page.evaluate(() => [...document.querySelectorAll('#study-merit option')].map((o) => o.value));
    assert.deepEqual(options, doc.figures.filter((f) => doc.rows.some((r) => r.summary && f in r.summary)));
    assert.ok(options.includes('x_ds_p_ft') && !options.includes('capture_volume_ft2_rad'), options.join(', '));
    assert.deepEqual(await page.evaluate(() => [...document.querySelectorAll('#study-x option')].map((o) => o.value)), doc.pointers);

    await page.locator('#study-merit').selectOption('x_ds_p_ft');
    await page.locator('#study-x').selectOption('/game/evader/speed_ft_s');
    await page.locator('#study-curves').selectOption('/game/pursuer/speed_ft_s');
    await page.waitForFunction(() => {
      const gd = document.getElementById('plot-study');
      return gd.layout && /x_DS/.test(gd.layout.yaxis.title.text) && gd.layout.xaxis.title.text === '/game/evader/speed_ft_s'
        && gd.data.every((t) => t.name.startsWith('pursuer/speed_ft_s'));
    });
    const curves = await traces('plot-study');
    assert.deepEqual(curves.map((t) => t.name), ['pursuer/speed_ft_s = 850', 'pursuer/speed_ft_s = 900']);
    // Each curve: the rows' own x_DS at E 760, 780, 800.
    for (const [n, vp] of [[0, 850], [1, 900]]) {
      const want = [760, 780, 800].map((ve) => doc.rows.find((r) => r.params['/game/evader/speed_ft_s'] === ve
        && r.params['/game/pursuer/speed_ft_s'] === vp).summary.x_ds_p_ft);
      assert.ok(want.every((v) => typeof v === 'number'), `x_ds of P ${vp}: ${want}`);
      assert.deepEqual(curves[n].y, want, `curve ${n}`);
    }
    assert.match(await page.locator('#study-note').textContent(), /6 items; 6 points on 2 curves/);
    await shot('study-1280x800');

    // The same finished batch, loaded by its id in a fresh page.
    const fresh = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    try {
      await fresh.goto(`${base}/#study`);
      await fresh.waitForFunction(() => document.documentElement.dataset.ready === 'true');
      await fresh.locator('#study-batch').fill(batch.replace(/^batches\//, ''));
      await fresh.locator('#study-batch').press('Enter');
      await fresh.waitForFunction(() => window.pkb.study.drawn > 0 || document.getElementById('study-errors').textContent);
      assert.equal(await fresh.locator('#study-errors').textContent(), '');
      const n = await fresh.evaluate(() => document.getElementById('plot-study').data.map((t) => t.x.length));
      assert.deepEqual(n, [3, 3]);
    } finally {
      await fresh.close();
    }
    assert.deepEqual(pageErrors, [], 'uncaught errors on the page');
  });
});
