// End-to-end test of the dashboard's access token, in real headless Chromium against a
// `pkbarrier serve` that has tokens (PKB_TOKENS): without a token the API refuses the
// dashboard's calls (401) and the form says to enter one; with the token typed into the
// header's field, the chapter V case runs to its results, its progress long-polled (an
// EventSource cannot send the Authorization header); the token stays in the tab's
// sessionStorage across a reload, never in localStorage.
//
// Run: node --test tests/e2e/   (tools/test.sh does). Environment as dashboard.test.mjs.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

import { closeAll, startServe } from './support.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const bin = process.env.PKB_BIN || path.join(root, 'build/server/pkbarrier');
const browserPath = process.env.PKB_CHROMIUM || '/usr/bin/chromium';
const TOKEN = 'e2e-dashboard-token-0123456789';

let server, base, browser, page;
const sseRequests = [], authorized = [];

async function jobState(kind, timeout = 240_000) {
  await page.waitForFunction((k) => {
    const li = document.querySelector(`#job-list li[data-kind="${k}"]`);
    return li && li.dataset.state;
  }, kind, { timeout, polling: 200 });
  const row = page.locator(`#job-list li[data-kind="${kind}"]`).first();
  return { state: await row.getAttribute('data-state'), text: await row.locator('.job-state').textContent() };
}

describe('dashboard with access tokens', { timeout: 600_000 }, () => {
  before(async () => {
    assert.ok(fs.existsSync(bin), `no server binary at ${bin} (build first: tools/build.sh)`);
    ({ server, base } = await startServe(bin, { env: { ...process.env, PKB_TOKENS: `read,submit ${TOKEN}` } }));
    browser = await chromium.launch({ executablePath: browserPath, args: ['--no-sandbox'] });
    page = await (await browser.newContext({ viewport: { width: 1280, height: 800 } })).newPage();
    page.setDefaultTimeout(60_000);
    page.on('request', (r) => {
      if (r.url().endsWith('/events')) sseRequests.push(r.url());
      if (r.headers().authorization === `Bearer ${TOKEN}`) authorized.push(r.url());
    });
    await page.goto(`${base}/`);
    await page.waitForFunction(() => document.documentElement.dataset.ready === 'true');
  });

  after(async () => {
    await closeAll(browser, server);
  });

  test('without a token the calls are refused (401) and the form says to enter one', async () => {
    await page.locator('#preset-chapter5').click();
    await page.locator('#pursuer_speed').press('Enter');
    const s = await jobState('endpoints');
    assert.equal(s.state, 'failed', s.text);
    assert.match(s.text, /bearer token/);
    await page.waitForFunction(() => /access token/.test(document.getElementById('form-errors').textContent));
    assert.equal(authorized.length, 0);
  });

  test('with the token typed in, the chapter V case runs to its results, long-polled', async () => {
    await page.locator('#api-token').fill(TOKEN);
    await page.locator('#pursuer_speed').press('Enter');
    // The newest rows are this run's.
    await page.waitForFunction(() => document.querySelectorAll('#job-list li[data-kind="partition"]').length >= 2,
      null, { timeout: 60_000 });
    await page.waitForFunction(() => ['endpoints', 'trajectories', 'partition'].every((k) => {
      const li = document.querySelector(`#job-list li[data-kind="${k}"]`);
      return li && li.dataset.state === 'done';
    }), null, { timeout: 240_000, polling: 200 });
    assert.ok(authorized.some((u) => u.endsWith('/v1/analyses')), 'no submission carried the token');
    assert.equal(sseRequests.length, 0, 'an event stream cannot carry the token: progress must be long-polled');
    await page.waitForFunction(() => ['plot-loci', 'plot-trajectories', 'plot-partition']
      .every((id) => (document.getElementById(id).data || []).length > 0));
  });

  test('the token stays for the tab (sessionStorage), not beyond it (localStorage)', async () => {
    await page.reload();
    await page.waitForFunction(() => document.documentElement.dataset.ready === 'true');
    assert.equal(await page.locator('#api-token').inputValue(), TOKEN);
    assert.equal(await page.evaluate(() => JSON.stringify(localStorage).includes('token')), false);
    await page.locator('#api-token').fill('');
    assert.equal(await page.evaluate(() => sessionStorage.getItem('pkb.token')), null);
  });
});
