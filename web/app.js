// The dashboard: a form for the game, the thesis's figures and the 3-D capture region,
// fed by the public API only (api.js). State for tests and the console: window.pkb.
/* global Plotly */
import { ApiError, cancelOperation, runAnalysis, setAccessToken } from './api.js';
import { initViews } from './compare.js';
import {
  drawEngagement, drawLoci, drawPartition, drawProjection, drawRegion, drawSlice, drawTrajectories,
  formatDegrees, moveEngagement, moveSlice, regionSlices, tracesCsv, tracesJson,
} from './plots.js';

const $ = (id) => document.getElementById(id);
const STRATEGIES = ['optimal', 'hard_left', 'hard_right', 'pure_pursuit', 'lead_pursuit', 'straight'];

/**
 * Plotly.js, loaded once the first frame is painted (compiling its 4.8 MB would otherwise
 * hold the first paint); every drawing waits for it.
 */
const plotlyReady = new Promise((resolve, reject) => {
  requestAnimationFrame(() => setTimeout(() => loadPlotly(resolve, reject), 0));
});

function loadPlotly(resolve, reject) {
  const script = document.createElement('script');
  script.src = '/web/plotly.min.js';
  script.async = true;
  script.onload = () => { pkb.plotlyReady = performance.now(); resolve(window.Plotly); };
  script.onerror = () => {
    $('form-errors').textContent = 'Plotly.js did not load (/web/plotly.min.js): figures cannot be drawn.';
    reject(new Error('Plotly.js did not load'));
  };
  document.head.appendChild(script);
}

const pkb = {
  results: {},      // kind → the last result document drawn
  jobs: [],         // {kind, name, state, progress}
  ready: null,      // ms since navigation start when the form was first usable
  plotlyReady: null,  // ms since navigation start when Plotly.js had loaded
  drawTimes: {},    // panel → ms the last draw took
};
window.pkb = pkb;

// ---- reading the form ------------------------------------------------------------------

/** A number input's value; undefined when empty (the API then names the missing field). */
function num(id) {
  const v = $(id).value.trim();
  if (v === '') return undefined;
  const n = Number(v);
  return Number.isFinite(n) ? n : v;  // a non-number is sent as given: the API says why it is wrong
}

/** A comma-separated list of numbers. */
function list(id) {
  return $(id).value.split(/[,\s]+/).filter((s) => s !== '').map((s) => (Number.isFinite(Number(s)) ? Number(s) : s));
}

function player(who) {
  const p = { speed_ft_s: num(`${who}_speed`) };
  const limit = $(`${who}_limit`).value;
  if (limit !== 'aircraft') p[limit] = num(`${who}_limit_value`);
  return p;
}

/** The game object; `forRegion`: the level-set kinds also take δ and a circle target. */
function game(forRegion) {
  const target = $('target_type').value === 'circle'
    ? { type: 'circle', radius_ft: num('target_radius') }
    : { pk: num('target_pk') };
  if (forRegion && target.pk !== undefined && num('target_delta') !== undefined) target.boresight_tolerance_deg = num('target_delta');
  return {
    model: $('model').value,
    altitude_ft: num('altitude_ft'),
    pursuer: player('pursuer'),
    evader: player('evader'),
    target,
  };
}

/** Whether any of the inputs has a value (an optional group is sent only then). */
const anyGiven = (...ids) => ids.some((id) => $(id).value.trim() !== '');

function regionSpec() {
  const grid = {
    x_ft: { min: num('grid_x_min'), max: num('grid_x_max'), nodes: num('grid_x_nodes') },
    y_ft: { min: num('grid_y_min'), max: num('grid_y_max'), nodes: num('grid_y_nodes') },
    psi_nodes: num('grid_psi_nodes'),
  };
  if (anyGiven('grid_psi_min', 'grid_psi_max')) grid.psi_deg = { min: num('grid_psi_min'), max: num('grid_psi_max') };
  if ($('model').value === 'variable_velocity') {
    // The 5-D grid's speed axes; left blank, the API's defaults (each aircraft's speed domain).
    for (const [who, id] of [['pursuer', 'pv'], ['evader', 'ev']]) {
      const ids = ['min', 'max', 'nodes'].map((e) => `grid_${id}_${e}`);
      if (anyGiven(...ids)) grid[`${who}_speed_ft_s`] = { min: num(ids[0]), max: num(ids[1]), nodes: num(ids[2]) };
    }
  }
  return {
    grid,
    scheme: {
      spatial: $('scheme_spatial').value, time: $('scheme_time').value,
      cfl: num('cfl'), dissipation: $('scheme_dissipation').value,
    },
    horizon_s: num('horizon'),
  };
}

export const requests = {
  endpoints: () => ({ kind: 'endpoints', game: game(false), loci: { pk: list('loci_pk') } }),
  trajectories: () => ({
    kind: 'trajectories', game: game(false), nu: list('traj_nu'),
    integration: { horizon_s: num('traj_horizon'), sample_spacing_s: num('sample_spacing') },
  }),
  partition: () => ({ kind: 'partition', game: game(false), integration: { sample_spacing_s: num('sample_spacing') } }),
  capture_region: () => ({
    kind: 'capture_region', game: game(true), ...regionSpec(),
    output: { isosurface: true, values: 'base64_float32' },
  }),
  simulate: () => ({
    kind: 'simulate', game: game(true),
    start: { x_ft: num('start_x'), y_ft: num('start_y'), psi_rad: num('start_psi') },
    strategies: { pursuer: $('strategy_pursuer').value, evader: $('strategy_evader').value },
    capture_region: regionSpec(),
    horizon_s: num('sim_horizon'), step_s: num('sim_step'),
  }),
};

// ---- the API's field messages beside the fields ----------------------------------------

/** The form control for a violation's JSON Pointer in a request of `kind`, or null. */
function fieldFor(pointer, kind) {
  let best = null, bestScore = -1;
  for (const el of document.querySelectorAll('[data-pointer]')) {
    if (el.closest('[hidden]')) continue;
    for (const token of el.dataset.pointer.split(/\s+/)) {
      const colon = token.indexOf(':');
      if (colon > 0 && token.slice(0, colon) !== kind) continue;
      const p = colon > 0 ? token.slice(colon + 1) : token;
      let score = -1;
      if (p === pointer) score = 3000;
      else if (pointer.startsWith(p + '/')) score = 1000 + p.length;   // a field inside this one
      else if (p.startsWith(pointer + '/')) score = 500 - p.length;    // the missing parent of this one
      if (score > bestScore) { best = el; bestScore = score; }
    }
  }
  return best;
}

function clearViolations() {
  for (const el of document.querySelectorAll('.field-error')) el.remove();
  for (const el of document.querySelectorAll('[aria-invalid="true"]')) {
    el.removeAttribute('aria-invalid');
    el.setAttribute('aria-describedby', (el.getAttribute('aria-describedby') || '').split(' ').filter((s) => !s.startsWith('err-')).join(' '));
  }
  $('form-errors').textContent = '';
}

function showViolations(kind, problem) {
  const errors = problem.errors || problem.violations || [];
  const general = [];
  for (const v of errors) {
    const text = `${v.rule}${v.value !== null && v.value !== undefined ? ` (got ${JSON.stringify(v.value)})` : ''}`;
    const el = fieldFor(v.field, kind);
    if (!el) { general.push(`${kind}: ${v.field || '(document)'}: ${text}`); continue; }
    const id = `err-${el.id}`;
    let msg = $(id);
    if (!msg) {
      msg = document.createElement('p');
      msg.id = id;
      msg.className = 'field-error';
      msg.setAttribute('role', 'alert');
      el.closest('.field').appendChild(msg);
      el.setAttribute('aria-describedby', `${el.getAttribute('aria-describedby') || ''} ${id}`.trim());
    }
    el.setAttribute('aria-invalid', 'true');
    msg.dataset.field = v.field;
    if (!msg.textContent.split('; ').includes(text)) msg.textContent = msg.textContent ? `${msg.textContent}; ${text}` : text;
  }
  if (!errors.length) general.push(`${kind}: ${problem.title || 'error'}: ${problem.detail || ''}`);
  if (general.length) $('form-errors').textContent = [...new Set([...$('form-errors').textContent.split('\n').filter(Boolean), ...general])].join('\n');
  const first = document.querySelector('[aria-invalid="true"]');
  if (first) first.focus();
}

// ---- operations: progress from the event stream, cancel --------------------------------

function jobRow(kind) {
  const li = document.createElement('li');
  li.className = 'job';
  li.dataset.kind = kind;
  const label = document.createElement('span');
  label.className = 'job-kind';
  label.textContent = kind;
  const bar = document.createElement('progress');
  bar.max = 1; bar.value = 0;
  bar.setAttribute('aria-label', `${kind} progress`);
  const state = document.createElement('span');
  state.className = 'job-state';
  state.textContent = 'submitting';
  const cancel = document.createElement('button');
  cancel.type = 'button';
  cancel.textContent = 'Cancel';
  cancel.disabled = true;
  cancel.setAttribute('aria-label', `Cancel ${kind}`);
  li.append(label, bar, state, cancel);
  $('job-list').prepend(li);
  while ($('job-list').children.length > 12) $('job-list').lastChild.remove();
  return { li, bar, state, cancel };
}

/** Runs the form's request of `kind` as a row of the operations list; `info.operation` gets its id. */
async function run(kind, info = {}) {
  const request = requests[kind]();
  const job = { kind, name: null, state: 'submitting', progress: 0 };
  pkb.jobs.push(job);
  const row = jobRow(kind);
  row.cancel.addEventListener('click', async () => {
    if (!job.name) return;
    row.cancel.disabled = true;
    try { await cancelOperation(job.name); } catch (e) { row.state.textContent = `cancel failed: ${e.message}`; }
  });
  try {
    const result = await runAnalysis(request, {
      onOperation: (name) => {
        job.name = name; row.cancel.disabled = false; row.li.dataset.operation = name;
        info.operation = name.replace(/^operations\//, '');
        row.li.title = name;
      },
      onProgress: (fraction, meta) => {
        job.progress = fraction;
        job.state = meta.cached ? 'cached' : meta.state || 'running';
        row.bar.value = fraction;
        row.state.textContent = `${job.state} ${Math.round(fraction * 100)}%`;
      },
    });
    job.state = result.status === 'ok' ? 'done' : result.status;
    // The result's own message (a capture region's convergence, a partition's notes) in its row.
    const note = result.message ? `: ${result.message}` : '';
    row.state.textContent = result.status === 'ok' ? `done${job.name ? '' : ' (cached)'}${note}` : `${result.status}${note}`;
    row.bar.value = 1;
    row.li.dataset.state = job.state;
    return result;
  } catch (e) {
    const problem = e instanceof ApiError ? e.problem : { title: 'Error', detail: String(e) };
    job.state = (problem.type || '').endsWith('/cancelled') || /cancel/i.test(problem.detail || '') ? 'cancelled' : 'failed';
    row.li.dataset.state = job.state;
    row.state.textContent = `${job.state}: ${problem.detail || problem.title || e.message}`;
    if (e instanceof ApiError && (problem.errors || problem.violations)) showViolations(kind, problem);
    else if (e instanceof ApiError && (e.status === 401 || e.status === 403)) {
      $('form-errors').textContent = `${kind}: ${problem.detail || e.message} — enter an access token with the read and `
        + 'submit scopes in the header';
    } else if (job.state !== 'cancelled') $('form-errors').textContent = `${kind}: ${problem.detail || e.message}`;
    return null;
  } finally {
    row.cancel.disabled = true;
  }
}

async function timed(panel, fn) {
  await plotlyReady;
  const t0 = performance.now();
  await fn();
  pkb.drawTimes[panel] = performance.now() - t0;
}

async function runThesis() {
  clearViolations();
  const [ep, tr, pa] = await Promise.all([
    run('endpoints').then((r) => { if (r) { pkb.results.endpoints = r; return timed('loci', () => drawLoci($('plot-loci'), r)); } }),
    run('trajectories').then((r) => { if (r) { pkb.results.trajectories = r; return timed('trajectories', () => drawTrajectories($('plot-trajectories'), r)); } }),
    run('partition').then((r) => { if (r) { pkb.results.partition = r; return drawPartitionPanels(); } }),
  ]);
  return [ep, tr, pa];
}

function drawPartitionPanels() {
  const pa = pkb.results.partition && pkb.results.partition.status === 'ok' ? pkb.results.partition : null;
  const cr = pkb.results.capture_region || null;
  if (!pa && !cr) return Promise.resolve();
  return Promise.all([
    timed('partition', () => drawPartition($('plot-partition'), pa, cr)),
    timed('projection', () => drawProjection($('plot-projection'), pa, cr)),
  ]);
}

async function runRegion() {
  clearViolations();
  const r = await run('capture_region');
  if (!r) return;
  pkb.results.capture_region = r;
  await drawRegionPanel();
  await drawPartitionPanels();
}

async function drawRegionPanel() {
  const r = pkb.results.capture_region;
  const slices = regionSlices(r);
  const slider = $('slice-psi');
  slider.max = String(Math.max(0, slices.length - 1));
  // A new result starts at its middle slice (setting max clamps the old value, which could
  // leave the slider stuck at its end).
  slider.value = String(Math.floor(slices.length / 2));
  slider.disabled = slices.length < 2;
  updateSliceLabel(slices);
  const iso = r.isosurface;
  const tris = iso ? (iso.triangle_count ?? iso.triangles.length) : 0;
  $('region-note').textContent = `${r.status}${r.message ? `: ${r.message}` : ''}. Isosurface V = 0: ${tris} triangles` +
    (r.capture_volume_ft2_rad !== undefined ? `; capture volume ${r.capture_volume_ft2_rad.toPrecision(4)} ft²·rad` : '') +
    (r.time ? `; t reached ${r.time.t_reached_s} s${r.time.converged ? ` (converged at ${r.time.converged_at_s} s)` : ''}` : '') +
    (r.slice_speeds ? `; the 5-D value function's slice at the start speeds V_p ${r.slice_speeds.pursuer_ft_s}, V_e ${r.slice_speeds.evader_ft_s} ft/s` : '') + '.';
  pkb.triangleCount = tris;
  await timed('region', () => drawRegion($('plot-region'), r, Number(slider.value), $('show-isosurface').checked));
  await timed('slice', () => drawSlice($('plot-slice'), r, Number(slider.value)));
}

function updateSliceLabel(slices) {
  const s = slices[Number($('slice-psi').value)];
  $('slice-psi-value').textContent = s ? `${formatDegrees(s.psi_rad)}°` : '—';
}

let animation = null;
async function runSimulate() {
  clearViolations();
  const r = await run('simulate');
  if (!r) return;
  pkb.results.simulate = r;
  const slider = $('time-slider');
  const n = r.trajectory.t_s.length;
  slider.max = String(n - 1);
  slider.value = '0';
  slider.disabled = false;
  $('engagement-note').textContent = r.outcome === 'captured'
    ? `Captured at t = ${r.capture_time_s.toFixed(2)} s (pursuer ${r.request.strategies.pursuer}, evader ${r.request.strategies.evader}).`
    : `Escaped within the ${r.request.horizon_s} s horizon (pursuer ${r.request.strategies.pursuer}, evader ${r.request.strategies.evader}).`;
  await timed('engagement', () => drawEngagement($('plot-engagement'), r));
  play();
}

function showTime(i) {
  const r = pkb.results.simulate;
  $('time-value').textContent = `${r.trajectory.t_s[i].toFixed(2)} s`;
  return moveEngagement($('plot-engagement'), r, i);
}

function play() {
  const r = pkb.results.simulate;
  if (!r) return;
  if (animation) { cancelAnimationFrame(animation); animation = null; $('play').textContent = 'Play'; return; }
  const slider = $('time-slider');
  const n = Number(slider.max) + 1;
  if (Number(slider.value) >= n - 1) slider.value = '0';
  const duration = 4000;  // ms for the whole engagement
  const start = performance.now() - (Number(slider.value) / Math.max(1, n - 1)) * duration;
  $('play').textContent = 'Pause';
  pkb.animationDone = false;
  // One redraw at a time; the latest wanted frame is drawn next, and the last one always.
  let busy = false, want = 0, shown = -1;
  const pump = () => {
    if (busy || want === shown) return;
    busy = true;
    const k = want;
    showTime(k).then(() => {
      shown = k;
      busy = false;
      if (shown === n - 1) pkb.animationDone = true;
      pump();
    });
  };
  const frame = (now) => {
    // A frame's timestamp may precede `start` (it is the frame's start): clamp at 0.
    const i = Math.max(0, Math.min(n - 1, Math.round(((now - start) / duration) * (n - 1))));
    slider.value = String(i);
    want = i;
    pump();
    if (i < n - 1) animation = requestAnimationFrame(frame);
    else { animation = null; $('play').textContent = 'Play'; }
  };
  animation = requestAnimationFrame(frame);
}

// ---- downloads -------------------------------------------------------------------------

function save(filename, text, type) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = document.createElement('a');
  a.href = url; a.download = filename;
  document.body.appendChild(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

function addDownloads() {
  for (const panel of document.querySelectorAll('.panel')) {
    const gd = panel.querySelector('.plot');
    if (!gd) continue;
    const base = gd.id.replace(/^plot-/, 'pkbarrier-');
    const bar = document.createElement('div');
    bar.className = 'downloads';
    bar.setAttribute('role', 'group');
    bar.setAttribute('aria-label', `Download ${panel.querySelector('h2').firstChild.textContent.trim()}`);
    const button = (label, fn) => {
      const b = document.createElement('button');
      b.type = 'button'; b.textContent = label; b.dataset.download = label.toLowerCase();
      b.addEventListener('click', () => { if (gd.data && window.Plotly) fn(); });
      bar.appendChild(b);
    };
    button('PNG', () => Plotly.downloadImage(gd, { format: 'png', filename: base, width: 1200, height: 800 }));
    button('SVG', () => Plotly.downloadImage(gd, { format: 'svg', filename: base, width: 1200, height: 800 }));
    button('CSV', () => save(`${base}.csv`, tracesCsv(gd), 'text/csv'));
    button('JSON', () => save(`${base}.json`, JSON.stringify({ figure: gd.id, traces: tracesJson(gd) }), 'application/json'));
    panel.querySelector('h2').after(bar);
  }
}

// ---- views: the analyses (the figures above), compare, study (compare.js) ---------------

const VIEWS = ['analyses', 'compare', 'study'];

/** Shows the view a location hash names (#compare, #study; anything else: the analyses). */
function showView(hash) {
  const name = VIEWS.includes(String(hash).replace(/^#/, '')) ? String(hash).replace(/^#/, '') : 'analyses';
  for (const v of VIEWS) {
    $(`view-${v}`).hidden = v !== name;
    if (v === name) $(`view-link-${v}`).setAttribute('aria-current', 'page');
    else $(`view-link-${v}`).removeAttribute('aria-current');
  }
  pkb.view = name;
  // Figures drawn while their view was hidden have no size yet: fit them now.
  plotlyReady.then(() => {
    for (const gd of $(`view-${name}`).querySelectorAll('.plot.drawn')) Plotly.Plots.resize(gd);
  });
  if (name === 'compare') pkb.views.refreshOperations();
}

// ---- presets and wiring ----------------------------------------------------------------

function set(values) {
  for (const [id, v] of Object.entries(values)) { $(id).value = String(v); $(id).dispatchEvent(new Event('change')); }
}

const NO_PSI_RANGE = { grid_psi_min: '', grid_psi_max: '' };
const NO_SPEED_AXES = Object.fromEntries(['pv', 'ev'].flatMap((id) => ['min', 'max', 'nodes'].map((e) => [`grid_${id}_${e}`, ''])));

export const presets = {
  // Chapter V: two F-4Es at 20,000 ft, 850 and 780 ft/s, the P_K = 5/9 contour (2000 ft).
  chapter5: {
    model: 'constant_velocity', ...NO_PSI_RANGE, ...NO_SPEED_AXES,
    altitude_ft: 20000, pursuer_speed: 850, evader_speed: 780, pursuer_limit: 'aircraft', evader_limit: 'aircraft',
    target_type: 'pk', target_pk: 0.5555555555555556, target_delta: 2, sample_spacing: 0.5,
    traj_nu: '-1.5, -0.5, -0.05', traj_horizon: 12,
    // The core's default capture grid (capture_region.h CaptureGridSpec): X ∈ [−9000, −1000] ft
    // (p ∈ [−4000, 4000]), Y ∈ [−6000, 6000] ft, 360 ψ nodes; WENO5 + RK3, the API's default
    // scheme (ENO2 comes out 74 ft short of x_DS on this grid: docs/LEVELSET.md).
    grid_x_min: -9000, grid_x_max: -1000, grid_x_nodes: 41, grid_y_min: -6000, grid_y_max: 6000, grid_y_nodes: 61,
    grid_psi_nodes: 360, horizon: 40, scheme_spatial: 'weno5', scheme_time: 'rk3', cfl: 0.75,
    start_x: -9000, start_y: 1500, start_psi: 0.5, sim_horizon: 60, sim_step: 0.01,
  },
  // The air3D benchmark (Mitchell): unit speeds 5, turn rates 1, a capture circle of 5.
  air3d: {
    model: 'constant_velocity', ...NO_PSI_RANGE, ...NO_SPEED_AXES,
    pursuer_speed: 5, evader_speed: 5, pursuer_limit: 'turn_rate_rad_s', evader_limit: 'turn_rate_rad_s',
    pursuer_limit_value: 1, evader_limit_value: 1, target_type: 'circle', target_radius: 5,
    grid_x_min: -6, grid_x_max: 20, grid_x_nodes: 31, grid_y_min: -10, grid_y_max: 10, grid_y_nodes: 26,
    grid_psi_nodes: 30, horizon: 2.8, scheme_spatial: 'weno5', scheme_time: 'rk3', cfl: 0.75,
    start_x: 8, start_y: 2, start_psi: 3.14, sim_horizon: 10, sim_step: 0.01,
  },
  // Chapter VI: the same F-4Es with thrust and drag (variable velocity), end speeds 850 / 780
  // ft/s for the thesis analyses, start speeds for the 5-D capture region. Its grid is the
  // API's 5-D default (VvCaptureGridSpec: 400 ft, ψ [−90°, 90°] at 3.33°, 5 × 5 speeds over
  // the speed domain) with δ = 10°, three ψ cells (docs/LEVELSET.md).
  chapter6: {
    model: 'variable_velocity', ...NO_SPEED_AXES,
    altitude_ft: 20000, pursuer_speed: 850, evader_speed: 780, pursuer_limit: 'aircraft', evader_limit: 'aircraft',
    target_type: 'pk', target_pk: 0.5555555555555556, target_delta: 10, sample_spacing: 0.5,
    // ν near the VV x_DS (ν* = −0.0965, docs/VARIABLE_VELOCITY.md §5): paths that stay below
    // Mach 0.9 for the whole horizon (the other end point of each ν reaches it within 4 s).
    traj_nu: '-0.15, -0.1, -0.05', traj_horizon: 12,
    grid_x_min: -9000, grid_x_max: -1000, grid_x_nodes: 21, grid_y_min: -6000, grid_y_max: 6000, grid_y_nodes: 31,
    grid_psi_nodes: 55, grid_psi_min: -90, grid_psi_max: 90, horizon: 30, scheme_spatial: 'weno5', scheme_time: 'rk3',
    cfl: 0.75, start_x: -7000, start_y: 1500, start_psi: 0.3, sim_horizon: 30, sim_step: 0.01,
  },
};

function syncVisibility() {
  for (const who of ['pursuer', 'evader']) {
    const limit = $(`${who}_limit`).value;
    document.querySelector(`[data-show-limit="${who}"]`).hidden = limit === 'aircraft';
    $(`${who}_limit_unit`).textContent = limit === 'turn_rate_rad_s' ? 'rad/s' : 'g';
  }
  const t = $('target_type').value;
  for (const el of document.querySelectorAll('[data-target]')) el.hidden = el.dataset.target !== t;
  const m = $('model').value;
  for (const el of document.querySelectorAll('[data-model]')) el.hidden = el.dataset.model !== m;
}

function init() {
  for (const who of ['pursuer', 'evader']) {
    const sel = $(`strategy_${who}`);
    for (const s of STRATEGIES) sel.add(new Option(s.replace('_', ' '), s, s === 'optimal', s === 'optimal'));
  }
  for (const id of ['pursuer_limit', 'evader_limit', 'target_type', 'model']) $(id).addEventListener('change', syncVisibility);
  // The first view is the thesis's chapter V case, every field of it (the grid too).
  set(presets.chapter5);
  syncVisibility();
  $('game-form').addEventListener('submit', (ev) => { ev.preventDefault(); runThesis(); });
  // The access token: sent by every API call from now on; kept in sessionStorage (this tab).
  const token = $('api-token');
  token.value = sessionStorage.getItem('pkb.token') || '';
  setAccessToken(token.value);
  token.addEventListener('input', () => {
    setAccessToken(token.value);
    if (token.value) sessionStorage.setItem('pkb.token', token.value);
    else sessionStorage.removeItem('pkb.token');
  });
  $('token-form').addEventListener('submit', (ev) => ev.preventDefault());
  $('run-capture').addEventListener('click', runRegion);
  $('run-simulate').addEventListener('click', runSimulate);
  $('preset-chapter5').addEventListener('click', () => set(presets.chapter5));
  $('preset-air3d').addEventListener('click', () => set(presets.air3d));
  $('preset-chapter6').addEventListener('click', () => set(presets.chapter6));
  // The 2-D slice follows the slider at once; the 3-D plane once the slider rests (250 ms).
  let planeTimer = null;
  $('slice-psi').addEventListener('input', () => {
    const r = pkb.results.capture_region;
    if (!r) return;
    updateSliceLabel(regionSlices(r));
    const k = Number($('slice-psi').value);
    timed('slice', () => drawSlice($('plot-slice'), r, k));
    clearTimeout(planeTimer);
    planeTimer = setTimeout(() => timed('slice3d', () => moveSlice($('plot-region'), r, k)), 250);
  });
  $('show-isosurface').addEventListener('change', () => {
    if (pkb.results.capture_region) Plotly.restyle($('plot-region'), { visible: $('show-isosurface').checked }, [0]);
  });
  $('play').addEventListener('click', play);
  $('time-slider').addEventListener('input', () => { if (pkb.results.simulate) showTime(Number($('time-slider').value)); });
  addDownloads();
  pkb.views = initViews({
    run, plotlyReady, pkb, clearViolations,
    targetIsCircle: () => $('target_type').value === 'circle',
    // A sweep's base: the form's request, a capture region without its large outputs (a
    // batch's results share one budget; the study reads the summary).
    sweepBase: (kind) => {
      const r = requests[kind]();
      if (kind === 'capture_region') r.output = { isosurface: false };
      return r;
    },
  });
  window.addEventListener('hashchange', () => showView(location.hash));
  showView(location.hash);
  pkb.run = { thesis: runThesis, region: runRegion, simulate: runSimulate };
  pkb.ready = performance.now();
  document.documentElement.dataset.ready = 'true';
}

init();
