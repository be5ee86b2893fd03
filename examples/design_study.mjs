// The example design study of docs/DESIGN_STUDY.md (issue 15): the chapter V game swept over
// the pursuer's load limit, P_K and the evader's load limit (thesis ch. VII's 2.5 g evader),
// run as batches of `pkbarrier serve` and drawn by the dashboard's study view.
//
// Run through examples/design_study.sh (it builds the binary when it is missing). Steps:
//   1. starts `pkbarrier serve` on a free loopback port, everything in memory (--data-dir '');
//   2. POSTs each examples/design_study_*.batch.json to /v1/batches and polls it until done;
//   3. saves each batch's summary (GET /v1/batches/{id}/summary) as JSON and as CSV
//      (?format=csv) in docs/data/design_study_<name>.{json,csv};
//   4. opens the dashboard's study view (/#study) in headless Chromium (playwright-core, as
//      tests/e2e/ does), loads each batch by its id, chooses the figure of merit, the swept
//      parameter on the x axis and the one per curve, and saves the study panel as
//      docs/figures/design_study_<figure>.png;
//   5. the independent check: runs `pkbarrier analyze` (a separate process, no server) on the
//      single request of chosen items and compares its `summary` with the batch row's,
//      writing docs/data/design_study_check.json; exits 1 when a figure differs.
// Environment: PKB_BIN (the binary, default build/server/pkbarrier), PKB_CHROMIUM
// (default /usr/bin/chromium).
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

import { closeAll, startServe } from '../tests/e2e/support.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const bin = process.env.PKB_BIN || path.join(root, 'build/server/pkbarrier');
const browserPath = process.env.PKB_CHROMIUM || '/usr/bin/chromium';
const dataDir = path.join(root, 'docs/data');
const figDir = path.join(root, 'docs/figures');

const LOAD = '/game/pursuer/load_factor_max';
const PK = '/game/target/pk';
const EVADER = '/game/evader/load_factor_max';

// The batches (examples/design_study_<name>.batch.json) and the figures drawn from each.
const BATCHES = [
  { name: 'pk', figures: [
    { file: 'x_ds_vs_load_pk', merit: 'x_ds_p_ft', x: LOAD, curves: PK },
    { file: 'heading_band_vs_load_pk', merit: 'heading_band_max_width_rad', x: LOAD, curves: PK },
    { file: 'pq_area_vs_load_pk', merit: 'pq_area_ft2', x: LOAD, curves: PK },
  ] },
  { name: 'evader', figures: [
    { file: 'x_ds_vs_load_evader', merit: 'x_ds_p_ft', x: LOAD, curves: EVADER },
  ] },
  { name: 'evader_levelset', figures: [
    { file: 'levelset_rear_vs_load_evader', merit: 'rear_p_ft', x: LOAD, curves: EVADER },
    { file: 'levelset_pq_area_vs_load_evader', merit: 'pq_area_ft2', x: LOAD, curves: EVADER },
  ] },
];
// The items checked against `pkbarrier analyze` of their single request: {batch, params}.
const CHECKS = [
  { batch: 'pk', params: { [LOAD]: 5, [PK]: 0.5555555555555556 } },
  { batch: 'pk', params: { [LOAD]: 3, [PK]: 0.7 } },
  { batch: 'evader', params: { [LOAD]: 3, [EVADER]: 2.5 } },
  { batch: 'evader_levelset', params: { [LOAD]: 4, [EVADER]: 4.4742 } },
];
const SCALARS = ['rear_p_ft', 'front_p_ft', 'heading_band_max_width_rad', 'pq_area_ft2', 'capture_volume_ft2_rad', 'x_ds_p_ft'];

let server, browser, serverLog = () => '';

/** Sets `value` at JSON Pointer `pointer` of `doc` (creating objects on the way). */
function setPointer(doc, pointer, value) {
  const keys = pointer.split('/').slice(1).map((k) => k.replace(/~1/g, '/').replace(/~0/g, '~'));
  let o = doc;
  for (const k of keys.slice(0, -1)) o = (o[k] ??= {});
  o[keys.at(-1)] = value;
}

async function api(base, method, route, body) {
  const res = await fetch(`${base}${route}`, { method, headers: body ? { 'Content-Type': 'application/json' } : {},
    body: body ? JSON.stringify(body) : undefined });
  const text = await res.text();
  if (!res.ok) throw new Error(`${method} ${route}: ${res.status} ${text}`);
  return text;
}

async function main() {
  if (!fs.existsSync(bin)) throw new Error(`no server binary at ${bin} (build first: tools/build.sh)`);
  fs.mkdirSync(dataDir, { recursive: true });
  fs.mkdirSync(figDir, { recursive: true });
  const started = await startServe(bin);  // everything in memory (--data-dir '')
  server = started.server;
  serverLog = started.log;
  const { base } = started;

  // 1–3: the batches, one after another (each uses every worker), and their summaries.
  const summaries = {};
  for (const b of BATCHES) {
    const t0 = Date.now();
    const request = JSON.parse(fs.readFileSync(path.join(root, `examples/design_study_${b.name}.batch.json`), 'utf8'));
    const batch = JSON.parse(await api(base, 'POST', '/v1/batches', request));
    for (let s = batch; !s.done;) {
      await new Promise((r) => setTimeout(r, 500));
      s = JSON.parse(await api(base, 'GET', `/v1/${batch.name}`));
      if (s.done) console.log(`batch ${b.name}: ${batch.name}, ${JSON.stringify(s.counts)}, ${((Date.now() - t0) / 1000).toFixed(1)} s`);
    }
    b.id = batch.name.replace(/^batches\//, '');
    const doc = JSON.parse(await api(base, 'GET', `/v1/${batch.name}/summary`));
    // The ids are this run's (the service is in memory): keep the figures, not the ids.
    const { batch: _id, name: _name, ...kept } = doc;
    kept.rows = kept.rows.map(({ result_hash: _h, ...row }) => row);
    kept.request = request;
    summaries[b.name] = doc;
    fs.writeFileSync(path.join(dataDir, `design_study_${b.name}.json`), `${JSON.stringify(kept, null, 1)}\n`);
    const csv = await api(base, 'GET', `/v1/${batch.name}/summary?format=csv`);
    fs.writeFileSync(path.join(dataDir, `design_study_${b.name}.csv`), csv.replace(/\r\n/g, '\n'));
  }

  // 4: the figures, drawn by the dashboard's study view.
  browser = await chromium.launch({ executablePath: browserPath, args: ['--no-sandbox'] });
  const page = await (await browser.newContext({ viewport: { width: 1400, height: 900 } })).newPage();
  page.setDefaultTimeout(60_000);
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e.stack || e)));
  await page.goto(`${base}/#study`);
  await page.waitForFunction(() => document.documentElement.dataset.ready === 'true');
  for (const b of BATCHES) {
    const before = await page.evaluate(() => window.pkb.study.drawn);
    await page.locator('#study-batch').fill(b.id);
    await page.locator('#study-batch').press('Enter');
    await page.waitForFunction((n) => window.pkb.study.drawn > n || document.getElementById('study-errors').textContent, before);
    const err = await page.locator('#study-errors').textContent();
    if (err) throw new Error(`study view, batch ${b.name}: ${err}`);
    for (const f of b.figures) {
      const n = await page.evaluate(() => window.pkb.study.drawn);
      // Selecting the value a select already has fires no change: draw at least once.
      await page.locator('#study-merit').selectOption(f.merit);
      await page.locator('#study-x').selectOption(f.x);
      await page.locator('#study-curves').selectOption(f.curves);
      await page.locator('#study-merit').dispatchEvent('change');
      await page.waitForFunction(({ n, f }) => {
        const s = window.pkb.study;
        const gd = document.getElementById('plot-study'), tail = f.curves.split('/').slice(2).join('/');
        return s.drawn > n && s.selection.merit === f.merit && s.selection.x === f.x && s.selection.curves === f.curves
          && gd.layout && gd.layout.xaxis.title.text === f.x && gd.data.length > 0 && gd.data.every((t) => t.name.startsWith(tail));
      }, { n, f });
      await page.waitForTimeout(300);  // Plotly's transition
      // The note names the batch by its id, new every run (the service is in memory): name
      // its request file instead, so that a rerun redraws the same picture.
      await page.evaluate((file) => {
        const note = document.getElementById('study-note');
        note.textContent = note.textContent.replace(/^batches\/[^:]*/, file);
      }, `examples/design_study_${b.name}.batch.json`);
      await page.locator('#panel-study').screenshot({ path: path.join(figDir, `design_study_${f.file}.png`) });
      console.log(`figure docs/figures/design_study_${f.file}.png: ${await page.locator('#study-note').textContent()}`);
    }
  }
  if (pageErrors.length) throw new Error(`errors on the page:\n${pageErrors.join('\n')}`);

  // 5: the independent check, `pkbarrier analyze` of single items.
  const checks = [];
  let failed = 0;
  for (const c of CHECKS) {
    const b = BATCHES.find((x) => x.name === c.batch);
    const request = JSON.parse(fs.readFileSync(path.join(root, `examples/design_study_${b.name}.batch.json`), 'utf8'));
    const single = structuredClone(request.base);
    for (const [p, v] of Object.entries(c.params)) setPointer(single, p, v);
    const row = summaries[c.batch].rows.find((r) => Object.entries(c.params).every(([p, v]) => r.params[p] === v));
    if (!row) throw new Error(`no row of batch ${c.batch} with ${JSON.stringify(c.params)}`);
    let out;
    try {
      out = execFileSync(bin, ['analyze', '--quiet', '--compact', '-'], { input: JSON.stringify(single), maxBuffer: 1 << 28 });
    } catch (e) {
      if (e.status !== 1) throw e;  // 1: ran, status not ok; its document is still printed
      out = e.stdout;
    }
    const doc = JSON.parse(out);
    const figures = {};
    for (const k of SCALARS) {
      if (!(k in doc.summary) && !(row.summary && k in row.summary)) continue;
      const batchValue = row.summary ? row.summary[k] : null, analyzeValue = doc.summary[k];
      figures[k] = { batch: batchValue, analyze: analyzeValue, equal: batchValue === analyzeValue };
      if (batchValue !== analyzeValue) failed++;
    }
    checks.push({ batch: c.batch, params: c.params, status: { batch: row.status, analyze: doc.status }, figures });
    if (row.status !== doc.status) failed++;
  }
  fs.writeFileSync(path.join(dataDir, 'design_study_check.json'), `${JSON.stringify({
    what: 'each item\'s figures of merit from the batch summary (GET /v1/batches/{id}/summary) against `pkbarrier analyze` of the single request (base with the item\'s swept values), a separate process without the server',
    checks }, null, 1)}\n`);
  console.log(`check: ${checks.length} items against pkbarrier analyze, ${failed} differences (docs/data/design_study_check.json)`);
  if (failed) throw new Error(`${failed} figures differ between the batch and pkbarrier analyze`);
}

try {
  await main();
} catch (e) {
  console.error(String(e.stack || e));
  if (serverLog()) console.error(`server log:\n${serverLog()}`);
  process.exitCode = 1;
} finally {
  await closeAll(browser, server);
}
