// The compare and study views (README "Dashboard"): configurations overlaid on the same axes
// with a table of their figures of merit, and a figure of merit against a batch's swept
// parameter. Like the rest of the dashboard a plain client of the public API: the figures of
// merit are the documents' own `summary` objects (api/README.md) and a batch's rows
// GET /v1/batches/{id}/summary; nothing here recomputes what the service provides (the
// table's differences are the one subtraction it adds). State for tests: window.pkb.compare,
// window.pkb.study.
/* global Plotly */
import {
  ApiError, followBatch, getBatchSummary, getOperationResult, getResult, listFinishedOperations, submitBatch,
} from './api.js';
import { COLORS, V_ZERO, draw, equalAxes, formatDegrees, headingRange, regionSlices } from './plots.js';

const DEG = 180 / Math.PI;
const $ = (id) => document.getElementById(id);

/** `#rrggbb` with alpha `a` as an rgba() colour. */
function rgba(hex, a) {
  const n = parseInt(hex.slice(1), 16);
  return `rgba(${(n >> 16) & 255},${(n >> 8) & 255},${n & 255},${a})`;
}

const lineColor = (c) => [[0, c], [1, c]];

// ---- overlaid figures --------------------------------------------------------------------
// A configuration: {label, color, docs: {capture_region?, partition?, …}} (result documents).

/**
 * `text` for a Plotly trace name or title: Plotly reads a pseudo-HTML subset there (<b>, <br>,
 * entities), so a label the user typed is escaped to show as typed.
 */
export const plotlyText = (text) => String(text).replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;');
/** A swept value as text: numbers and strings as they are, objects and arrays as JSON. */
export const sweptValueText = (v) => (v !== null && typeof v === 'object' ? JSON.stringify(v) : String(v));
const okDoc = (d) => (d && d.status === 'ok' ? d : null);

/**
 * The ψ slice of a capture region nearest to `psiRad` (the whole value grid when the
 * document has `values`, else its requested `slices.psi`): {slice, exact} or null.
 */
export function nearestSlice(region, psiRad) {
  const slices = regionSlices(region);
  if (!slices.length) return null;
  const diff = (a) => Math.abs(Math.atan2(Math.sin(a - psiRad), Math.cos(a - psiRad)));
  let best = 0;
  for (let k = 1; k < slices.length; k++) if (diff(slices[k].psi_rad) < diff(slices[best].psi_rad)) best = k;
  // With the whole value grid, the nearest node is the slice asked for (within half a ψ
  // cell); with only the requested slices, anything farther than rounding is another ψ.
  const spacing = region.values && region.grid && region.grid.psi_rad ? region.grid.psi_rad.spacing : 0;
  const exact = diff(slices[best].psi_rad) <= Math.max(1e-6, 0.5 * spacing + 1e-9);
  return { slice: slices[best], exact };
}

/** The p-axis partition (q = 0): each configuration's heading band, level-set line, ends and x_ds. */
export function drawComparePartition(gd, configs) {
  const traces = [], shapes = [];
  let lo = Infinity, hi = -Infinity;
  for (const c of configs) {
    const pa = okDoc(c.docs.partition), cr = okDoc(c.docs.capture_region);
    const group = c.label, label = plotlyText(c.label);
    const band = (rows, name, dash) => {
      const pts = rows.map((b) => ({
        p: b.p_ft !== undefined ? b.p_ft : 0.5 * (b.p_min_ft + b.p_max_ft), lo: b.heading_min_rad * DEG, hi: b.heading_max_rad * DEG,
      })).sort((a, b) => a.p - b.p);
      traces.push({ type: 'scatter', mode: 'lines', name: `${name} (lowest)`, legendgroup: group, showlegend: false,
        x: pts.map((p) => p.p), y: pts.map((p) => p.lo), line: { color: c.color, width: 1, dash } });
      traces.push({ type: 'scatter', mode: 'lines', name, legendgroup: group, fill: 'tonexty', fillcolor: rgba(c.color, 0.15),
        x: pts.map((p) => p.p), y: pts.map((p) => p.hi), line: { color: c.color, width: 1, dash } });
    };
    const ends = (axis, dash) => {
      for (const key of ['rear_p_ft', 'front_p_ft']) {
        if (typeof axis[key] !== 'number') continue;
        shapes.push({ type: 'line', xref: 'x', yref: 'paper', x0: axis[key], x1: axis[key], y0: 0, y1: 1,
          line: { color: c.color, dash, width: 1 } });
      }
    };
    if (pa && pa.p_axis) {
      const ax = pa.p_axis;
      if (ax.interval_bounded_by_x_ds === false) {
        traces.push({ type: 'scatter', mode: 'markers', name: `${label}: p-axis crossings (thesis, 4-D points)`, legendgroup: group,
          x: (ax.crossings || []).map((x) => x.p_ft), y: (ax.crossings || []).map((x) => x.relative_heading_rad * DEG),
          marker: { size: 4, color: c.color } });
      } else band(ax.heading_band || [], `${label}: capture headings (thesis partition)`, 'solid');
      ends(ax, 'dot');
      const xds = pa.dispersal && pa.dispersal.x_ds;
      if (xds && typeof xds.p_ft === 'number') {
        traces.push({ type: 'scatter', mode: 'markers', name: `${label}: x_ds`, legendgroup: group,
          x: [xds.p_ft], y: [xds.relative_heading_rad * DEG], marker: { symbol: 'star', size: 12, color: c.color } });
      }
    }
    if (cr && cr.slices && cr.slices.q0) {
      const q0 = cr.slices.q0;
      traces.push({ type: 'contour', name: `${label}: level set V = 0 at q = 0`, legendgroup: group, showscale: false, showlegend: true,
        x: q0.p_ft, y: q0.psi_rad.map((r) => r * DEG), z: q0.value, contours: V_ZERO, colorscale: lineColor(c.color),
        line: { color: c.color, width: 2, dash: 'dash' }, hoverinfo: 'skip' });
    } else if (cr && cr.p_axis) band(cr.p_axis.heading_band || [], `${label}: capture headings (level set)`, 'dash');
    if (cr && cr.p_axis) ends(cr.p_axis, 'dash');
    const range = headingRange(pa, cr);
    if (range) { lo = Math.min(lo, range[0]); hi = Math.max(hi, range[1]); }
  }
  return draw(gd, traces, {
    shapes,
    xaxis: { title: { text: 'p (ft), on the p axis (q = 0)' } },
    yaxis: { title: { text: 'relative heading ψ (deg)' }, range: Number.isFinite(lo) ? [lo, hi] : undefined },
  });
}

/** The p–q projection: the thesis's region (optimal paths) and the level set's min over ψ. */
export function drawCompareProjection(gd, configs) {
  const traces = [];
  for (const c of configs) {
    const pa = okDoc(c.docs.partition), cr = okDoc(c.docs.capture_region);
    const label = plotlyText(c.label);
    if (pa && pa.pq_projection) {
      const pts = pa.pq_projection;
      traces.push({ type: 'scatter', mode: 'lines', name: `${label}: optimal paths inside (thesis)`, legendgroup: c.label,
        x: pts.map((p) => p.p_ft), y: pts.map((p) => p.q_ft), fill: 'toself', fillcolor: rgba(c.color, 0.12),
        line: { color: c.color, width: 1 } });
      const xds = pa.dispersal && pa.dispersal.x_ds;
      if (xds && typeof xds.p_ft === 'number') {
        traces.push({ type: 'scatter', mode: 'markers', name: `${label}: x_ds`, legendgroup: c.label, showlegend: false,
          x: [xds.p_ft], y: [xds.q_ft], marker: { symbol: 'star', size: 12, color: c.color } });
      }
    }
    if (cr && cr.slices && cr.slices.projection) {
      const pr = cr.slices.projection;
      traces.push({ type: 'contour', name: `${label}: min over ψ of V = 0 (level set)`, legendgroup: c.label, showscale: false,
        showlegend: true, x: pr.p_ft, y: pr.q_ft, z: pr.value, contours: V_ZERO, colorscale: lineColor(c.color),
        line: { color: c.color, width: 2, dash: 'dash' }, hoverinfo: 'skip' });
    }
  }
  return draw(gd, traces, equalAxes('p (ft)', 'q (ft)'));
}

/**
 * The region's outline V = 0 in the p–q plane at heading `psiRad`, one line per configuration
 * with a capture region (its nearest ψ slice). Resolves to notes for slices that are not at ψ.
 */
export async function drawCompareOutline(gd, configs, psiRad) {
  const traces = [], notes = [];
  for (const c of configs) {
    const cr = okDoc(c.docs.capture_region);
    if (!cr) continue;
    const near = nearestSlice(cr, psiRad);
    if (!near) { notes.push(`${c.label}: its document has no ψ slice`); continue; }
    const s = near.slice;
    if (!near.exact) notes.push(`${c.label}: nearest slice in its document at ψ = ${formatDegrees(s.psi_rad)}° (run it with values for every ψ)`);
    traces.push({ type: 'contour', name: `${plotlyText(c.label)}: V = 0 at ψ = ${formatDegrees(s.psi_rad)}°`, legendgroup: c.label, showscale: false,
      showlegend: true, x: s.p_ft, y: s.q_ft, z: s.value, contours: V_ZERO, colorscale: lineColor(c.color),
      line: { color: c.color, width: 2 }, hoverinfo: 'skip' });
  }
  await draw(gd, traces, equalAxes('p (ft)', 'q (ft)'));
  return notes;
}

// ---- figures of merit (the documents' `summary`) -----------------------------------------

const MERITS = {
  rear_p_ft: 'rear end of the p-axis interval (q = 0, ψ = 0)',
  front_p_ft: 'front end of the p-axis interval (q = 0, ψ = 0)',
  heading_band_width_rad: 'capture heading band width along the p axis',
  heading_band_max_width_rad: 'widest capture heading band on the p axis',
  pq_area_ft2: 'area of the p–q projection',
  capture_volume_ft2_rad: 'capture volume in (X, Y, ψ)',
  x_ds_p_ft: 'dispersal point x_DS, p',
  time_to_capture_s: 'time to capture',
};
const SOURCES = { capture_region: 'level set', partition: 'thesis partition', simulate: 'engagement', dispersal: 'dispersal' };

/** The unit a field name ends in (the API's convention: units in the names). */
export function unitOf(field) {
  const m = /_(ft2_rad|ft2|ft_s|ft|rad_s|rad|deg|s)$/.exec(field);
  return m ? { ft2_rad: 'ft²·rad', ft2: 'ft²', ft_s: 'ft/s', ft: 'ft', rad_s: 'rad/s', rad: 'rad', deg: 'deg', s: 's' }[m[1]] : '';
}

const num = (v) => (typeof v === 'number' && Number.isFinite(v) ? v : null);
const startText = (s) => `X = ${s.x_ft} ft, Y = ${s.y_ft} ft, ψ = ${s.psi_rad} rad`;

/**
 * A summary object (api/README.md "Summary") as a flat list of figures: [{key, field, label,
 * unit, value}], value null when the service did not find it. `scalar` (the study, as the
 * batch summary's columns): numbers only, `time_to_capture_s` the t_s of the first reference
 * start, no per-p band. Otherwise (the table): the time to capture one figure per start, and
 * the band's widths per p one figure whose value is the list [{p_ft, width_rad}].
 */
export function flattenSummary(summary, { scalar = false } = {}) {
  const out = [];
  for (const [field, v] of Object.entries(summary || {})) {
    const label = MERITS[field] || field.replace(/_/g, ' ');
    const unit = unitOf(field);
    if (Array.isArray(v)) {
      if (field === 'time_to_capture_s') {
        if (scalar) {
          out.push({ key: field, field, label: `${label} (first reference start)`, unit, value: v.length ? num(v[0].t_s) : null });
        } else {
          for (const e of v) {
            if (!e || !e.start) continue;
            out.push({ key: `${field}@${JSON.stringify(e.start)}`, field, unit, value: num(e.t_s), label: `${label} from ${startText(e.start)}` });
          }
        }
      } else if (!scalar) {
        out.push({ key: field, field, label, unit, value: v, list: true });
      }
    } else if (v === null || typeof v === 'number') {
      out.push({ key: field, field, label, unit, value: num(v) });
    }
  }
  return out;
}

/**
 * The table's rows: one per (document kind, figure) that any configuration has, values per
 * configuration — a number, null (not found) or undefined (not in its documents).
 */
export function meritRows(configs) {
  const rows = new Map();
  configs.forEach((c, i) => {
    for (const [kind, doc] of Object.entries(c.docs)) {
      if (!doc || !doc.summary) continue;
      for (const f of flattenSummary(doc.summary)) {
        const key = `${kind}|${f.key}`;
        if (!rows.has(key)) rows.set(key, { ...f, key, kind, source: SOURCES[kind] || kind, values: new Array(configs.length).fill(undefined) });
        rows.get(key).values[i] = f.value;
      }
    }
  });
  const order = Object.keys(MERITS);
  const rank = (f) => (order.includes(f) ? order.indexOf(f) : order.length);
  return [...rows.values()].sort((a, b) => rank(a.field) - rank(b.field) || a.source.localeCompare(b.source));
}

/** A figure as shown: six significant digits, an angle also in degrees. */
export function formatMerit(v, unit) {
  if (v === undefined) return '—';
  if (v === null) return 'not found';
  if (Array.isArray(v)) {
    // The band's widths per p: how many and where (the p-axis figure draws them).
    const ps = v.map((e) => e.p_ft).filter((x) => typeof x === 'number');
    if (!v.length) return 'not found';
    return `${v.length} values, p ${Number(Math.min(...ps).toPrecision(5))} … ${Number(Math.max(...ps).toPrecision(5))} ft`;
  }
  const text = String(Number(v.toPrecision(6)));
  return unit === 'rad' ? `${text} (${(v * DEG).toFixed(2)}°)` : text;
}

function formatDifference(v, ref, unit) {
  if (num(v) === null || num(ref) === null) return '';
  const d = v - ref;
  const sign = d > 0 ? '+' : d < 0 ? '−' : '±';
  const abs = String(Number(Math.abs(d).toPrecision(4)));
  const rel = ref !== 0 ? ` (${sign}${Math.abs((100 * d) / ref).toFixed(1)} %)` : '';
  return `${sign}${abs}${unit === 'rad' ? ` (${sign}${Math.abs(d * DEG).toFixed(2)}°)` : rel}`;
}

/** Fills `table` with the figures of merit of `configs` and their differences from configs[ref]. */
export function renderMeritTable(table, configs, ref) {
  const rows = meritRows(configs);
  table.replaceChildren();
  const head = table.createTHead().insertRow();
  const th = (row, text, attrs = {}) => {
    const cell = document.createElement('th');
    cell.textContent = text;
    for (const [k, v] of Object.entries(attrs)) cell.setAttribute(k, v);
    row.appendChild(cell);
    return cell;
  };
  th(head, 'Figure of merit', { scope: 'col' });
  th(head, 'from', { scope: 'col' });
  th(head, 'unit', { scope: 'col' });
  configs.forEach((c, i) => {
    const cell = th(head, c.label, { scope: 'col', 'data-config': String(i) });
    cell.style.borderBottom = `3px solid ${c.color}`;
    if (i !== ref) th(head, `${c.label} − ${configs[ref].label}`, { scope: 'col', 'data-config': String(i), 'data-difference': '' });
  });
  const body = table.createTBody();
  for (const r of rows) {
    const tr = body.insertRow();
    tr.dataset.key = r.key;
    th(tr, r.label, { scope: 'row' });
    tr.insertCell().textContent = r.source;
    tr.insertCell().textContent = r.unit;
    configs.forEach((c, i) => {
      const td = tr.insertCell();
      td.className = 'num';
      td.dataset.config = String(i);
      td.textContent = formatMerit(r.values[i], r.unit);
      if (r.values[i] === null) td.title = 'the service found no value for this figure';
      if (Array.isArray(r.values[i])) {
        td.title = r.values[i].map((e) => `p ${e.p_ft} ft: ${e.width_rad === null ? 'none' : `${e.width_rad} rad`}`).join('\n');
      }
      if (i !== ref) {
        const dd = tr.insertCell();
        dd.className = 'num diff';
        dd.dataset.config = String(i);
        dd.dataset.difference = '';
        dd.textContent = formatDifference(r.values[i], r.values[ref], r.unit);
      }
    });
  }
  if (!rows.length) {
    const td = body.insertRow().insertCell();
    td.colSpan = 3 + 2 * configs.length;
    td.className = 'note';
    td.textContent = configs.length ? 'No figures of merit: these documents carry no `summary`.' : 'Add configurations to compare.';
  }
  return rows;
}

// ---- the study view's data (GET /v1/batches/{id}/summary) -------------------------------

/**
 * The swept parameters and figures of merit of a batch summary: {params: [pointer],
 * merits: [{key, label, unit}]} — its `pointers` and `figures` (the CSV's columns), the
 * figures that some row has; without those lists, whatever the rows carry.
 */
export function studyColumns(doc) {
  const rows = doc.rows || [];
  const params = Array.isArray(doc.pointers) ? [...doc.pointers] : [];
  const merits = new Map();
  for (const row of rows) {
    if (!Array.isArray(doc.pointers)) for (const p of Object.keys(row.params || {})) if (!params.includes(p)) params.push(p);
    for (const f of flattenSummary(row.summary, { scalar: true })) {
      if (!merits.has(f.key)) merits.set(f.key, { key: f.key, label: f.label, unit: f.unit, field: f.field });
    }
  }
  let m = [...merits.values()];
  if (Array.isArray(doc.figures)) m = doc.figures.map((name) => merits.get(name)).filter(Boolean);
  return { params, merits: m };
}

/** The figure `key` of a batch row (null: not found or the item has no summary). */
function rowMerit(row, key) {
  const f = flattenSummary(row.summary, { scalar: true }).find((x) => x.key === key);
  return f ? f.value : null;
}

const shortPointer = (p) => p.replace(/^\/game\//, '').replace(/^\//, '');

/**
 * The study figure: merit against the swept parameter `x`, one curve per value of the other
 * swept parameters (`curves` first in each name). Resolves to {curves, points, missing}.
 */
export async function drawStudy(gd, doc, { merit, x, curves }) {
  const { params, merits } = studyColumns(doc);
  const m = merits.find((f) => f.key === merit);
  const others = [curves, ...params.filter((p) => p !== x && p !== curves)].filter((p) => p && p !== x && params.includes(p));
  const groups = new Map();
  let missing = 0, points = 0;
  for (const row of doc.rows || []) {
    const params_ = row.params || {};
    if (!(x in params_)) continue;
    const y = row.summary ? rowMerit(row, merit) : null;
    if (y === null) missing++;
    else points++;
    const key = JSON.stringify(others.map((p) => params_[p]));
    if (!groups.has(key)) groups.set(key, { values: others.map((p) => params_[p]), pts: [] });
    const xv = params_[x];
    groups.get(key).pts.push({ x: typeof xv === 'number' ? xv : sweptValueText(xv), y, item: row.item, state: row.state, status: row.status });
  }
  const numericX = [...groups.values()].every((g) => g.pts.every((p) => typeof p.x === 'number'));
  const colorKeys = [...new Set([...groups.values()].map((g) => JSON.stringify(g.values[0])))];
  const dashes = ['solid', 'dash', 'dot', 'dashdot'];
  const otherKeys = [...new Set([...groups.values()].map((g) => JSON.stringify(g.values.slice(1))))];
  const traces = [...groups.values()].map((g) => {
    if (numericX) g.pts.sort((a, b) => a.x - b.x);
    const color = COLORS[colorKeys.indexOf(JSON.stringify(g.values[0])) % COLORS.length];
    const name = plotlyText(others.length ? others.map((p, i) => `${shortPointer(p)} = ${sweptValueText(g.values[i])}`).join(', ')
      : m ? m.label : merit);
    return {
      type: 'scatter', mode: 'lines+markers', name, x: g.pts.map((p) => p.x), y: g.pts.map((p) => p.y),
      customdata: g.pts.map((p) => [p.item, p.status || p.state]),
      line: { color, dash: dashes[otherKeys.indexOf(JSON.stringify(g.values.slice(1))) % dashes.length] }, marker: { size: 7, color },
      hovertemplate: `${plotlyText(shortPointer(x))} %{x}<br>%{y}<br>item %{customdata[0]} (%{customdata[1]})<extra>%{fullData.name}</extra>`,
    };
  });
  await draw(gd, traces, {
    xaxis: { title: { text: plotlyText(x) }, type: numericX ? 'linear' : 'category' },
    yaxis: { title: { text: m ? `${m.label}${m.unit ? ` (${m.unit})` : ''}` : merit } },
    legend: { orientation: 'v', x: 1.02, xanchor: 'left', y: 1, yanchor: 'top' },
    margin: { l: 70, r: 10, t: 20, b: 50 },
  });
  return { curves: traces.length, points, missing };
}

// ---- the views ---------------------------------------------------------------------------

const problemText = (e) => (e instanceof ApiError ? e.problem.detail || e.problem.title || e.message : String(e.message || e));

/** One-line description of a configuration's game, from its documents' canonical requests. */
function describe(docs) {
  const doc = Object.values(docs).find((d) => d && d.request && d.request.game);
  if (!doc) return '';
  const g = doc.request.game, t = g.target || {};
  const limit = (p) => (p.load_factor_max !== undefined ? `, n ${p.load_factor_max}` : p.turn_rate_rad_s !== undefined ? `, ω ${p.turn_rate_rad_s} rad/s` : '');
  const target = t.type === 'circle' ? `circle ${t.radius_ft} ft` : t.pk !== undefined ? `P_K ${Number(t.pk.toPrecision(4))}` : `contour ${t.contour_semi_minor_ft} ft`;
  return `${g.model === 'variable_velocity' ? 'VV, ' : ''}P ${g.pursuer.speed_ft_s}${limit(g.pursuer)} / E ${g.evader.speed_ft_s}${limit(g.evader)} ft/s, `
    + `${g.altitude_ft} ft, ${target}`;
}

/**
 * Wires the compare and study views. `run(kind, info)` runs the form's request of a kind
 * through the operations list (app.js), resolving to its result document or null.
 */
export function initViews({ run, plotlyReady, pkb, targetIsCircle, clearViolations, sweepBase }) {
  const compare = { configs: [], reference: 0, drawn: 0 };
  // generation: the latest loadStudy's number; an older load that finishes later is dropped.
  const study = { doc: null, batch: null, drawn: 0, generation: 0 };
  pkb.compare = compare;
  pkb.study = study;
  let nextLetter = 0;

  const setError = (id, text) => { $(id).textContent = text || ''; };

  async function redraw() {
    await plotlyReady;
    const configs = compare.configs;
    // Nothing to draw yet: the panels keep their "run an analysis" placeholder.
    if (!configs.length && !compare.drawn) { compare.rows = renderMeritTable($('compare-table'), configs, 0); return; }
    if (compare.reference >= configs.length) compare.reference = 0;
    const sel = $('compare-reference');
    sel.replaceChildren(...configs.map((c, i) => new Option(c.label, String(i), false, i === compare.reference)));
    sel.disabled = configs.length < 2;
    compare.rows = renderMeritTable($('compare-table'), configs, compare.reference);
    const psi = Number($('compare-psi').value) / DEG;
    await Promise.all([
      drawComparePartition($('plot-compare-partition'), configs),
      drawCompareProjection($('plot-compare-projection'), configs),
      drawCompareOutline($('plot-compare-slice0'), configs, 0).then((n) => { $('compare-slice0-note').textContent = n.join('; '); }),
      drawOutline(psi),
    ]);
    compare.drawn++;
  }

  async function drawOutline(psi) {
    const notes = await drawCompareOutline($('plot-compare-outline'), compare.configs, psi);
    $('compare-outline-note').textContent = notes.join('; ');
  }

  function renderList() {
    const list = $('compare-list');
    list.replaceChildren();
    compare.configs.forEach((c, i) => {
      const li = document.createElement('li');
      li.className = 'config';
      li.dataset.index = String(i);
      const sw = document.createElement('span');
      sw.className = 'swatch';
      sw.style.background = c.color;
      sw.setAttribute('aria-hidden', 'true');
      const label = document.createElement('strong');
      label.textContent = c.label;
      const what = document.createElement('span');
      what.className = 'config-what';
      const kinds = Object.entries(c.docs).map(([k, d]) => `${k}${d.status !== 'ok' ? ` (${d.status})` : ''}${c.ids[k] ? ` ${c.ids[k]}` : ''}`);
      what.textContent = `${c.description} — ${kinds.join(', ')}`;
      const remove = document.createElement('button');
      remove.type = 'button';
      remove.textContent = 'Remove';
      remove.setAttribute('aria-label', `Remove configuration ${c.label}`);
      remove.addEventListener('click', () => {
        compare.configs.splice(i, 1);
        // The reference stays the same configuration (the first when it was this one).
        if (i < compare.reference) compare.reference--;
        else if (i === compare.reference) compare.reference = 0;
        renderList();
        redraw().catch(reportTo('compare-errors'));
      });
      li.append(sw, label, what, remove);
      list.appendChild(li);
    });
  }

  function addConfig(docs, ids, given) {
    const label = (given || '').trim() || String.fromCharCode(65 + (nextLetter % 26)) + (nextLetter >= 26 ? String(Math.floor(nextLetter / 26)) : '');
    nextLetter++;
    const used = new Set(compare.configs.map((c) => c.color));
    const color = COLORS.find((c) => !used.has(c)) || COLORS[compare.configs.length % COLORS.length];
    compare.configs.push({ label, color, docs, ids, description: describe(docs) });
    $('compare-label').value = '';
    renderList();
    refreshOperations();
    return redraw();
  }

  async function addFromForm() {
    setError('compare-errors', '');
    clearViolations();
    const kinds = [];
    if ($('compare-with-region').checked) kinds.push('capture_region');
    if ($('compare-with-partition').checked) {
      if (targetIsCircle()) $('compare-errors').textContent = 'The thesis partition needs a P_K target: the circle target has the capture region only.';
      else kinds.push('partition');
    }
    if ($('compare-with-simulate').checked) kinds.push('simulate');
    if (!kinds.length) { if (!$('compare-errors').textContent) setError('compare-errors', 'Choose what to run: the capture region, the thesis partition, the engagement.'); return; }
    const label = $('compare-label').value;
    const button = $('compare-add-form');
    button.disabled = true;
    try {
      const docs = {}, ids = {};
      await Promise.all(kinds.map(async (k) => {
        const info = {};
        const r = await run(k, info);
        if (r) { docs[k] = r; if (info.operation) ids[k] = info.operation; }
      }));
      if (!Object.keys(docs).length) { setError('compare-errors', 'No result to compare: see the operations list.'); return; }
      await addConfig(docs, ids, label);
    } finally {
      button.disabled = false;
    }
  }

  async function addFromIds() {
    setError('compare-errors', '');
    const tokens = $('compare-ids').value.split(/[,\s]+/).filter(Boolean);
    if (!tokens.length) { setError('compare-errors', 'Enter one or more operation ids (or result hashes).'); return; }
    const button = $('compare-add-ids');
    button.disabled = true;
    try {
      const docs = {}, ids = {};
      for (const t of tokens) {
        let doc;
        try {
          doc = /^[0-9a-f]{64}$/.test(t) ? await getResult(t) : await getOperationResult(t);
        } catch (e) {
          setError('compare-errors', `${t}: ${problemText(e)}`);
          return;
        }
        if (!doc || !doc.kind) { setError('compare-errors', `${t}: not a result document`); return; }
        if (docs[doc.kind]) { setError('compare-errors', `${t}: a second ${doc.kind} in one configuration (add it as another)`); return; }
        docs[doc.kind] = doc;
        ids[doc.kind] = t.replace(/^.*operations\//, '');
      }
      $('compare-ids').value = '';
      await addConfig(docs, ids, $('compare-label').value);
    } finally {
      button.disabled = false;
    }
  }

  async function refreshOperations() {
    const sel = $('compare-operations');
    try {
      const ops = await listFinishedOperations();
      const keep = sel.value;
      sel.replaceChildren(new Option(ops.length ? '— choose to add its id —' : '— none finished yet —', ''),
        ...ops.map((op) => {
          const id = op.name.replace(/^operations\//, '');
          const when = (op.metadata.end_time || op.metadata.create_time || '').replace('T', ' ').replace(/\.\d+Z$/, 'Z');
          return new Option(`${op.metadata.kind} · ${id} · ${op.metadata.result_status || ''} · ${when}`, id);
        }));
      sel.value = keep;
    } catch (e) {
      sel.replaceChildren(new Option(`(the operations list: ${problemText(e)})`, ''));
    }
  }

  // Event handlers' promises end here: an error (Plotly, the form, the network) is shown in
  // the view's error box, never an unhandled rejection.
  const reportTo = (box) => (e) => setError(box, problemText(e));
  const inCompare = (f) => () => Promise.resolve().then(f).catch(reportTo('compare-errors'));
  const inStudy = (f) => () => Promise.resolve().then(f).catch(reportTo('study-errors'));

  $('compare-add-form').addEventListener('click', inCompare(addFromForm));
  $('compare-add-ids').addEventListener('click', inCompare(addFromIds));
  $('compare-ids').addEventListener('keydown', (ev) => { if (ev.key === 'Enter') { ev.preventDefault(); inCompare(addFromIds)(); } });
  $('compare-operations').addEventListener('focus', refreshOperations);
  $('compare-operations').addEventListener('change', () => {
    const id = $('compare-operations').value;
    if (!id) return;
    const now = $('compare-ids').value.split(/[,\s]+/).filter(Boolean);
    if (!now.includes(id)) $('compare-ids').value = [...now, id].join(', ');
    $('compare-operations').value = '';
  });
  $('compare-refresh').addEventListener('click', refreshOperations);
  $('compare-reference').addEventListener('change', inCompare(() => { compare.reference = Number($('compare-reference').value); return redraw(); }));
  const showPsi = () => { $('compare-psi-value').textContent = `${formatDegrees(Number($('compare-psi').value) / DEG)}°`; };
  $('compare-psi').addEventListener('input', inCompare(() => { showPsi(); return plotlyReady.then(() => drawOutline(Number($('compare-psi').value) / DEG)); }));
  showPsi();

  // ---- study ----
  function fillSelect(sel, options, keep) {
    sel.replaceChildren(...options.map(([v, t]) => new Option(t, v)));
    if (options.some(([v]) => v === keep)) sel.value = keep;
    sel.disabled = options.length === 0;
  }

  function studyChoices() {
    const { params, merits } = studyColumns(study.doc);
    const x0 = $('study-x').value, c0 = $('study-curves').value, m0 = $('study-merit').value;
    // The first figure with a value anywhere, by default.
    const firstFound = merits.find((m) => (study.doc.rows || []).some((r) => rowMerit(r, m.key) !== null));
    fillSelect($('study-merit'), merits.map((m) => [m.key, `${m.label}${m.unit ? ` (${m.unit})` : ''}`]), m0 || (firstFound && firstFound.key));
    fillSelect($('study-x'), params.map((p) => [p, p]), x0);
    const x = $('study-x').value;
    const rest = params.filter((p) => p !== x);
    fillSelect($('study-curves'), rest.length ? rest.map((p) => [p, p]) : [['', '— one curve —']], c0);
    if (!rest.length) $('study-curves').disabled = true;
  }

  async function redrawStudy() {
    if (!study.doc) return;
    await plotlyReady;
    const sel = { merit: $('study-merit').value, x: $('study-x').value, curves: $('study-curves').value };
    study.selection = sel;
    if (!sel.merit || !sel.x) {
      $('study-note').textContent = 'This batch has no swept parameter with a figure of merit to draw.';
      return;
    }
    const r = await drawStudy($('plot-study'), study.doc, sel);
    const total = (study.doc.rows || []).length;
    $('study-note').textContent = `${study.doc.name || study.batch}: ${total} items; ${r.points} points on ${r.curves} curve${r.curves === 1 ? '' : 's'}`
      + (r.missing ? `; ${r.missing} without this figure (not found, failed or not ok)` : '') + '.';
    study.drawn++;
  }

  // Thrown from followBatch's progress callback to stop following a batch no longer shown.
  class StaleLoad extends Error {}

  async function loadStudy(idOrName) {
    setError('study-errors', '');
    const id = String(idOrName || $('study-batch').value).trim();
    if (!id) { setError('study-errors', 'Enter a batch id.'); return; }
    $('study-batch').value = id;
    const generation = ++study.generation;
    const stale = () => generation !== study.generation;
    try {
      $('study-state').textContent = 'waiting for the batch';
      const batch = await followBatch(id, (b) => {
        if (stale()) throw new StaleLoad();
        const c = b.counts || {};
        const done = (c.succeeded || 0) + (c.failed || 0) + (c.cancelled || 0);
        $('study-progress').value = c.total ? done / c.total : 0;
        $('study-state').textContent = `${b.state}: ${done} of ${c.total} items done`;
      });
      let doc;
      try {
        doc = await getBatchSummary(id);
      } catch (e) {
        if (e instanceof ApiError && e.status === 404) throw new Error(`this service has no batch summary (GET /v1/${batch.name}/summary answered 404)`);
        throw e;
      }
      if (stale()) return;  // another batch was loaded meanwhile: it owns the view
      study.batch = batch.name;
      study.doc = doc;
      $('study-progress').value = 1;
      $('study-state').textContent = `${batch.state}: ${(batch.counts || {}).total} items`;
      studyChoices();
      await redrawStudy();
    } catch (e) {
      if (e instanceof StaleLoad || stale()) return;
      setError('study-errors', `${id}: ${problemText(e)}`);
      $('study-state').textContent = '';
    }
  }

  /**
   * A sweep's values: `from:to:step` as the API's range {from, to, step}, else comma-separated
   * values (numbers where they parse, strings otherwise).
   */
  const values = (text) => {
    const range = /^\s*([^:,\s]+)\s*:\s*([^:,\s]+)\s*:\s*([^:,\s]+)\s*$/.exec(text);
    if (range && range.slice(1).every((x) => Number.isFinite(Number(x)))) {
      const [from, to, step] = range.slice(1).map(Number);
      return { from, to, step };
    }
    return text.split(',').map((s) => s.trim()).filter(Boolean).map((s) => (Number.isFinite(Number(s)) ? Number(s) : s));
  };
  const given = (v) => (Array.isArray(v) ? v.length > 0 : true);

  async function runSweep() {
    setError('study-errors', '');
    clearViolations();
    const sweep = {};
    for (const n of ['1', '2']) {
      const p = $(`study-p${n}`).value.trim(), v = values($(`study-v${n}`).value);
      if (!p && !given(v)) continue;
      if (!p || !given(v)) { setError('study-errors', `Parameter ${n}: give both its JSON Pointer and its values.`); return; }
      sweep[p] = v;
    }
    if (!Object.keys(sweep).length) { setError('study-errors', 'Give at least one swept parameter.'); return; }
    const button = $('study-run');
    button.disabled = true;
    try {
      const batch = await submitBatch({ base: sweepBase($('study-kind').value), sweep });
      await loadStudy(batch.name);
    } catch (e) {
      const errs = e instanceof ApiError ? e.problem.errors || [] : [];
      setError('study-errors', errs.length ? errs.map((v) => `${v.field}: ${v.rule}`).join('\n') : problemText(e));
    } finally {
      button.disabled = false;
    }
  }

  $('study-load').addEventListener('click', inStudy(() => loadStudy()));
  $('study-batch').addEventListener('keydown', (ev) => { if (ev.key === 'Enter') { ev.preventDefault(); inStudy(() => loadStudy())(); } });
  $('study-run').addEventListener('click', inStudy(runSweep));
  $('study-x').addEventListener('change', inStudy(() => { studyChoices(); return redrawStudy(); }));
  $('study-merit').addEventListener('change', inStudy(redrawStudy));
  $('study-curves').addEventListener('change', inStudy(redrawStudy));

  redraw().catch(reportTo('compare-errors'));
  return { redraw, refreshOperations, loadStudy, addFromForm, addFromIds };
}
