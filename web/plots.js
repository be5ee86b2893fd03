// The figures: each takes a result document of the public API (api/README.md) and draws
// it with Plotly (the global `Plotly`, /web/plotly.min.js). Angles are shown in degrees,
// lengths in ft; E-body X = p − p_offset_ft (5000 ft), Y = q.
/* global Plotly */

const DEG = 180 / Math.PI;

/** An angle in degrees with one decimal; a value that rounds to zero prints 0.0, not −0.0. */
export function formatDegrees(rad) {
  const text = (rad * DEG).toFixed(1);
  return Number(text) === 0 ? '0.0' : text;
}
// The V = 0 line alone (a constraint contour shaded the wrong side of it).
export const V_ZERO = { coloring: 'lines', start: 0, end: 0, size: 1, showlabels: false };
export const COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22'];

export const PLOT_CONFIG = {
  responsive: true,
  displaylogo: false,
  toImageButtonOptions: { format: 'svg' },
};

function baseLayout(extra) {
  return Object.assign({
    margin: { l: 60, r: 20, t: 20, b: 10 },
    // Below the x-axis title (at −0.22 the legend's first row ran over the title).
    legend: { orientation: 'h', x: 0, y: -0.3, yanchor: 'top' },
    font: { size: 12 },
    autosize: true,
    uirevision: 'keep',
  }, extra);
}

export const equalAxes = (xTitle, yTitle) => ({
  xaxis: { title: { text: xTitle }, zeroline: true },
  yaxis: { title: { text: yTitle }, scaleanchor: 'x', scaleratio: 1, zeroline: true },
});

export function draw(gd, traces, layout) {
  gd.classList.add('drawn');
  return Plotly.react(gd, traces, baseLayout(layout), PLOT_CONFIG);
}

// ---- Figs 4–5: admissible end-point loci (kind endpoints with loci) ---------------------
export function drawLoci(gd, endpoints) {
  const groups = new Map();
  const spurious = { x: [], y: [] };
  for (const locus of endpoints.loci || []) {
    for (const pt of locus.points) {
      if (pt.spurious) { spurious.x.push(pt.x1_ft); spurious.y.push(pt.x2_ft); continue; }
      const key = `${locus.half_plane}|${pt.pk.toFixed(4)}|${pt.branch}`;
      if (!groups.has(key)) groups.set(key, { half: locus.half_plane, pk: pt.pk, branch: pt.branch, pts: [] });
      groups.get(key).pts.push({ nu: locus.nu, x: pt.x1_ft, y: pt.x2_ft });
    }
  }
  const pks = [...new Set([...groups.values()].map((g) => g.pk.toFixed(4)))].sort();
  const traces = [];
  for (const g of groups.values()) {
    g.pts.sort((a, b) => a.nu - b.nu);
    const color = COLORS[pks.indexOf(g.pk.toFixed(4)) % COLORS.length];
    traces.push({
      type: 'scatter', mode: 'lines+markers',
      name: `P_K ${g.pk.toFixed(3)}, ${g.half}, branch ${g.branch}`,
      legendgroup: g.pk.toFixed(4),
      x: g.pts.map((p) => p.x), y: g.pts.map((p) => p.y),
      text: g.pts.map((p) => `ν = ${p.nu.toFixed(3)}`),
      line: { color, dash: g.half === 'upper' ? 'solid' : 'dot' }, marker: { size: 4, color },
      hovertemplate: 'x1 %{x:.0f} ft<br>x2 %{y:.0f} ft<br>%{text}<extra>%{fullData.name}</extra>',
    });
  }
  const eps = (endpoints.end_points || []).filter((e) => !e.spurious);
  traces.push({
    type: 'scatter', mode: 'markers', name: 'end points of the game\'s target',
    x: eps.map((e) => e.x1_ft), y: eps.map((e) => e.x2_ft),
    text: eps.map((e) => `ν = ${e.nu.toFixed(3)} ${e.half_plane} b${e.branch}`),
    marker: { symbol: 'circle-open', size: 7, color: '#000' },
  });
  if (spurious.x.length) {
    traces.push({ type: 'scatter', mode: 'markers', name: 'spurious (not admissible)', visible: 'legendonly', ...spurious,
      marker: { size: 3, color: '#aaa' } });
  }
  // One entry per P_K, half plane and branch: a column on the right, where a long list does
  // not run over the axis title as the horizontal legend below the plot would.
  return draw(gd, traces, {
    xaxis: { title: { text: 'x1 (ft)' } }, yaxis: { title: { text: 'x2 (ft)' } },
    legend: { orientation: 'v', x: 1.02, xanchor: 'left', y: 1, yanchor: 'top', font: { size: 10 } },
    margin: { l: 60, r: 10, t: 20, b: 40 },
  });
}

// ---- Figs 6, 8: optimal trajectories in the p–q frame -----------------------------------
export function drawTrajectories(gd, result, { arrowsEvery = 8 } = {}) {
  const traces = [];
  const switches = { pursuer: { x: [], y: [], text: [] }, evader: { x: [], y: [], text: [] } };
  const ends = { x: [], y: [], text: [] };
  (result.trajectories || []).forEach((tr, n) => {
    if (tr.status !== 'ok' || !tr.samples || tr.samples.length === 0) return;
    const color = COLORS[n % COLORS.length];
    const label = `ν ${tr.requested.nu} ${tr.requested.half_plane} b${tr.requested.branch}`;
    const s = tr.samples;
    traces.push({
      type: 'scatter', mode: 'lines', name: label, legendgroup: label,
      x: s.map((p) => p.p_ft), y: s.map((p) => p.q_ft),
      line: { color, width: 1.5 },
      customdata: s.map((p) => [p.t_s, p.relative_heading_rad * DEG]),
      hovertemplate: 'p %{x:.0f} ft, q %{y:.0f} ft<br>t %{customdata[0]:.1f} s, ψ %{customdata[1]:.1f}°<extra>' + label + '</extra>',
    });
    const a = s.filter((_, i) => i % arrowsEvery === 0);
    traces.push({
      type: 'scatter', mode: 'markers', name: `${label} heading`, legendgroup: label, showlegend: false,
      x: a.map((p) => p.p_ft), y: a.map((p) => p.q_ft),
      // E's heading relative to P, drawn from the +p axis (marker angles run clockwise from up).
      marker: { symbol: 'arrow', size: 10, color, angle: a.map((p) => 90 - p.relative_heading_rad * DEG) },
      hoverinfo: 'skip',
    });
    for (const ev of tr.events || []) {
      const who = ev.kind === 'pursuer_switch' ? 'pursuer' : ev.kind === 'evader_switch' ? 'evader' : null;
      if (!who) continue;
      switches[who].x.push(ev.p_ft); switches[who].y.push(ev.q_ft); switches[who].text.push(`${label}, t ${ev.t_s.toFixed(2)} s`);
    }
    if (tr.end_point) { ends.x.push(tr.end_point.p_ft); ends.y.push(tr.end_point.q_ft); ends.text.push(label); }
  });
  traces.push({ type: 'scatter', mode: 'markers', name: 'pursuer switches', ...switches.pursuer,
    marker: { symbol: 'x', size: 8, color: '#000' } });
  traces.push({ type: 'scatter', mode: 'markers', name: 'evader switches', ...switches.evader,
    marker: { symbol: 'diamond-open', size: 8, color: '#444' } });
  traces.push({ type: 'scatter', mode: 'markers', name: 'end points (t_f)', ...ends,
    marker: { symbol: 'square', size: 7, color: '#111' } });
  return draw(gd, traces, equalAxes('p (ft)', 'q (ft)'));
}

// ---- Fig 9: the p-axis partition -------------------------------------------------------
// The ψ range of Fig 9: the headings the thesis partition and the level set's captured part
// of q = 0 (V ≤ 0) reach, with a margin — not the q = 0 slice's whole [−180°, 180°], which
// would flatten the band when the region arrives. Undefined (autorange) when neither has any.
export function headingRange(partition, region) {
  const psi = [];
  const ax = partition && partition.p_axis;
  if (ax) {
    for (const b of ax.heading_band || []) psi.push(b.heading_min_rad * DEG, b.heading_max_rad * DEG);
    for (const c of ax.crossings || []) psi.push(c.relative_heading_rad * DEG);
  }
  const q0 = region && region.slices && region.slices.q0;
  if (q0) {
    q0.value.forEach((row, i) => { if (row.some((v) => v <= 0)) psi.push(q0.psi_rad[i] * DEG); });
  } else if (region && region.p_axis) {
    for (const b of region.p_axis.heading_band || []) psi.push(b.heading_min_rad * DEG, b.heading_max_rad * DEG);
  }
  if (!psi.length) return undefined;
  const lo = Math.min(...psi), hi = Math.max(...psi), pad = Math.max(5, 0.1 * (hi - lo));
  return [Math.max(-180, lo - pad), Math.min(180, hi + pad)];
}

// `partition` (kind partition) and/or `region` (kind capture_region): either may be null.
export function drawPartition(gd, partition, region) {
  const traces = [];
  const shapes = [];
  const addBand = (band, name, color) => {
    const pts = band.map((b) => ({
      p: b.p_ft !== undefined ? b.p_ft : 0.5 * (b.p_min_ft + b.p_max_ft),
      lo: b.heading_min_rad * DEG, hi: b.heading_max_rad * DEG,
    })).sort((a, b) => a.p - b.p);
    traces.push({ type: 'scatter', mode: 'lines', name: `${name}: lowest capture heading`, legendgroup: name, showlegend: false,
      x: pts.map((p) => p.p), y: pts.map((p) => p.lo), line: { color, width: 1 } });
    traces.push({ type: 'scatter', mode: 'lines', name, legendgroup: name, fill: 'tonexty',
      x: pts.map((p) => p.p), y: pts.map((p) => p.hi), line: { color, width: 1 } });
  };
  const pAxisMarks = (axis, name, color) => {
    for (const [key, label] of [['rear_p_ft', 'rear'], ['front_p_ft', 'front']]) {
      if (axis[key] === undefined) continue;
      shapes.push({ type: 'line', xref: 'x', yref: 'paper', x0: axis[key], x1: axis[key], y0: 0, y1: 1,
        line: { color, dash: 'dash', width: 1 } });
    }
    traces.push({ type: 'scatter', mode: 'markers+text', name: `${name}: rear / front end`,
      x: [axis.rear_p_ft, axis.front_p_ft], y: [0, 0], text: ['rear', 'front'], textposition: 'top center',
      marker: { symbol: 'line-ns-open', size: 14, color } });
  };
  if (partition && partition.p_axis) {
    const ax = partition.p_axis;
    // Variable velocity without an x_DS-bounded interval (docs/VARIABLE_VELOCITY.md §5b): no
    // band is claimed, and every crossing is shown, as the (p, ψ) of its 4-D point.
    const unbounded = ax.interval_bounded_by_x_ds === false;
    if (!unbounded) addBand(ax.heading_band || [], 'capture headings (thesis partition)', '#1f77b4');
    const c = (ax.crossings || []).filter((x) => x.within_interval || unbounded);
    traces.push({ type: 'scatter', mode: 'markers',
      name: unbounded ? 'optimal paths crossing the p axis (4-D points: V_p, V_e not shown; no interval)'
        : 'optimal paths crossing the p axis',
      x: c.map((x) => x.p_ft), y: c.map((x) => x.relative_heading_rad * DEG),
      marker: { size: unbounded ? 5 : 3, color: '#555' } });
    pAxisMarks(ax, 'thesis', '#1f77b4');
    const xds = partition.dispersal && partition.dispersal.x_ds;
    if (xds) {
      traces.push({ type: 'scatter', mode: 'markers', name: 'dispersal point x_ds',
        x: [xds.p_ft], y: [xds.relative_heading_rad * DEG], marker: { symbol: 'star', size: 12, color: '#d62728' } });
    }
  }
  if (region && region.slices && region.slices.q0) {
    const q0 = region.slices.q0;
    traces.push({ type: 'contour', name: 'level set V = 0 at q = 0', showscale: false, showlegend: true,
      x: q0.p_ft, y: q0.psi_rad.map((r) => r * DEG), z: q0.value,
      contours: V_ZERO, colorscale: [[0, '#2ca02c'], [1, '#2ca02c']], line: { color: '#2ca02c', width: 2 } });
  } else if (region && region.p_axis) {
    addBand(region.p_axis.heading_band || [], 'capture headings (level set)', '#2ca02c');
  }
  if (region && region.p_axis) pAxisMarks(region.p_axis, 'level set', '#2ca02c');
  return draw(gd, traces, {
    shapes,
    xaxis: { title: { text: 'p (ft), on the p axis (q = 0)' } },
    yaxis: { title: { text: 'relative heading ψ (deg)' }, range: headingRange(partition, region) },
  });
}

// ---- Fig 10: the p–q projection --------------------------------------------------------
export function drawProjection(gd, partition, region) {
  const traces = [];
  if (partition && partition.pq_projection) {
    const pts = partition.pq_projection;
    traces.push({ type: 'scatter', mode: 'lines+markers', name: 'optimal paths inside the capture region (thesis)',
      x: pts.map((p) => p.p_ft), y: pts.map((p) => p.q_ft), fill: 'toself', fillcolor: 'rgba(31,119,180,0.15)',
      line: { color: '#1f77b4', width: 1 }, marker: { size: 4, color: '#1f77b4' } });
    const xds = partition.dispersal && partition.dispersal.x_ds;
    if (xds) traces.push({ type: 'scatter', mode: 'markers', name: 'dispersal point x_ds', x: [xds.p_ft], y: [xds.q_ft],
      marker: { symbol: 'star', size: 12, color: '#d62728' } });
  }
  if (region && region.slices && region.slices.projection) {
    const pr = region.slices.projection;
    traces.push({ type: 'contour', name: 'min over ψ of V = 0 (level set)', showscale: false, showlegend: true,
      x: pr.p_ft, y: pr.q_ft, z: pr.value,
      contours: V_ZERO, colorscale: [[0, '#2ca02c'], [1, '#2ca02c']], line: { color: '#2ca02c', width: 2 } });
  }
  return draw(gd, traces, equalAxes('p (ft)', 'q (ft)'));
}

// ---- 3-D capture region: isosurface V = 0 and a movable ψ slice -------------------------

/**
 * The full value grid (output.values = base64_float32), or null. Layout: the core's
 * row-major order with ψ fastest — value[(i_X · n_Y + i_Y) · n_ψ + i_ψ]
 * (core capture_region.h, api/README.md capture_region).
 */
export function decodeValues(region) {
  const v = region.values;
  if (!v || v.encoding !== 'base64_float32_le' || !v.data || !region.grid) return null;
  if (region._decoded) return region._decoded;
  const bin = atob(v.data);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  const all = new Float32Array(bytes.buffer);
  const g = region.grid;
  const nx = g.x_ft.nodes, ny = g.y_ft.nodes, npsi = g.psi_rad.nodes;
  const f = region.slice_speeds ? speedSlice(all, g, nx * ny * npsi, region.slice_speeds) : all;
  if (!f || f.length !== nx * ny * npsi) return null;
  const off = g.p_offset_ft || 0;
  const p = Array.from({ length: nx }, (_, i) => g.x_ft.min + i * g.x_ft.spacing + off);
  const q = Array.from({ length: ny }, (_, j) => g.y_ft.min + j * g.y_ft.spacing);
  const psi = Array.from({ length: npsi }, (_, k) => g.psi_rad.min + k * g.psi_rad.spacing);
  const sliceAtPsi = (k) => {
    const rows = [];
    for (let j = 0; j < ny; j++) {
      const row = new Array(nx);
      for (let i = 0; i < nx; i++) row[i] = f[(i * ny + j) * npsi + k];
      rows.push(row);
    }
    return rows;
  };
  // Not enumerable: the result's JSON download stays the API's document.
  Object.defineProperty(region, '_decoded', { value: { nx, ny, npsi, p, q, psi, data: f, sliceAtPsi }, enumerable: false });
  return region._decoded;
}

/**
 * The (X, Y, ψ) block of a variable-velocity value grid at the start speeds: the grid is 5-D,
 * speeds first (value[((i_Vp · n_Ve + i_Ve) · block + n], api/README.md), and the block is
 * bilinear in the speeds between nodes, as the API's own slice (core SliceAtSpeeds). Null
 * when the sizes disagree.
 */
function speedSlice(all, g, block, speeds) {
  const ap = g.pursuer_speed_ft_s, ae = g.evader_speed_ft_s;
  if (!ap || !ae || all.length !== block * ap.nodes * ae.nodes) return null;
  const cell = (a, v) => {
    const t = Math.min(Math.max((v - a.min) / a.spacing, 0), a.nodes - 1);
    const i = Math.min(Math.floor(t), a.nodes - 2);
    return [i, t - i];
  };
  const [ip, wp] = cell(ap, speeds.pursuer_ft_s);
  const [ie, we] = cell(ae, speeds.evader_ft_s);
  const at = (i, j) => (i * ae.nodes + j) * block;
  const b00 = at(ip, ie), b01 = at(ip, ie + 1), b10 = at(ip + 1, ie), b11 = at(ip + 1, ie + 1);
  const out = new Float32Array(block);
  for (let n = 0; n < block; n++) {
    out[n] = (1 - wp) * ((1 - we) * all[b00 + n] + we * all[b01 + n]) + wp * ((1 - we) * all[b10 + n] + we * all[b11 + n]);
  }
  return out;
}

/** The ψ slices available to the slider: [{psi_rad, p_ft, q_ft, value (rows q)}], lazily. */
export function regionSlices(region) {
  const full = decodeValues(region);
  if (full) {
    return Array.from({ length: full.npsi }, (_, k) => ({
      psi_rad: full.psi[k], p_ft: full.p, q_ft: full.q,
      get value() { return full.sliceAtPsi(k); },
    }));
  }
  return (region.slices && region.slices.psi) || [];
}

function sliceTrace(slice) {
  const value = slice.value;
  const z = value.map((row) => row.map(() => slice.psi_rad * DEG));
  return {
    type: 'surface', name: `ψ slice ${formatDegrees(slice.psi_rad)}°`, showlegend: true,
    x: slice.p_ft, y: slice.q_ft, z, surfacecolor: value,
    colorscale: 'RdBu', reversescale: false, cmid: 0, opacity: 0.9,
    showscale: false,
    hovertemplate: 'p %{x:.1f}, q %{y:.1f}<br>V %{surfacecolor:.3g}<extra>slice</extra>',
  };
}

export function drawRegion(gd, region, sliceIndex, showIsosurface) {
  const traces = [];
  const iso = region.isosurface;
  if (iso && iso.vertices && iso.vertices.length) {
    traces.push({
      type: 'mesh3d', name: `V = 0 (${iso.triangle_count ?? iso.triangles.length} triangles)`, showlegend: true,
      x: iso.vertices.map((v) => v[0]), y: iso.vertices.map((v) => v[1]), z: iso.vertices.map((v) => v[2] * DEG),
      i: iso.triangles.map((t) => t[0]), j: iso.triangles.map((t) => t[1]), k: iso.triangles.map((t) => t[2]),
      color: '#2ca02c', opacity: 0.55, flatshading: true, visible: showIsosurface,
      lighting: { ambient: 0.5, diffuse: 0.7 }, hoverinfo: 'skip',
    });
  }
  const slices = regionSlices(region);
  if (slices.length) traces.push(sliceTrace(slices[Math.min(sliceIndex, slices.length - 1)]));
  gd.classList.add('drawn');
  return Plotly.react(gd, traces, baseLayout({
    // Room for the tick labels: a camera farther than Plotly's default (1.25) keeps the
    // labels of the near axes inside the panel.
    margin: { l: 10, r: 10, t: 10, b: 10 },
    scene: {
      xaxis: { title: { text: 'p (ft)' } }, yaxis: { title: { text: 'q (ft)' } },
      zaxis: { title: { text: 'ψ (deg)' } }, aspectmode: 'cube',
      camera: { eye: { x: 1.6, y: 1.6, z: 1.15 } },
    },
  }), PLOT_CONFIG);
}

/**
 * Moves the 3-D slice plane (the last trace). Plotly re-converts every trace of a 3-D scene
 * on any restyle (a large isosurface too), so callers do this once the slider rests and
 * follow the slider itself with drawSlice (2-D).
 */
export function moveSlice(gd, region, sliceIndex) {
  const slices = regionSlices(region);
  if (!slices.length || !gd.data) return Promise.resolve();
  const t = sliceTrace(slices[Math.min(sliceIndex, slices.length - 1)]);
  const idx = gd.data.length - 1;
  return Plotly.restyle(gd, { z: [t.z], surfacecolor: [t.surfacecolor], name: t.name, x: [t.x], y: [t.y] }, [idx]);
}

/** The ψ slice as a 2-D map of V with its V = 0 line: cheap to redraw while the slider moves. */
export function drawSlice(gd, region, sliceIndex) {
  const slices = regionSlices(region);
  if (!slices.length) return Promise.resolve();
  const s = slices[Math.min(sliceIndex, slices.length - 1)];
  const value = s.value;
  const label = `ψ = ${formatDegrees(s.psi_rad)}°`;
  const traces = [
    { type: 'heatmap', name: `V at ${label}`, x: s.p_ft, y: s.q_ft, z: value, colorscale: 'RdBu', zmid: 0,
      colorbar: { title: { text: 'V' }, len: 0.8 }, hovertemplate: 'p %{x:.1f}, q %{y:.1f}<br>V %{z:.3g}<extra></extra>' },
    { type: 'contour', name: `V = 0 at ${label}`, x: s.p_ft, y: s.q_ft, z: value, showscale: false, showlegend: true,
      contours: V_ZERO, colorscale: [[0, '#2ca02c'], [1, '#2ca02c']], line: { color: '#2ca02c', width: 2 }, hoverinfo: 'skip' },
  ];
  return draw(gd, traces, { ...equalAxes('p (ft)', 'q (ft)'), title: { text: label, font: { size: 12 } }, margin: { l: 60, r: 10, t: 30, b: 10 } });
}

// ---- Engagement (kind simulate), animated ----------------------------------------------
export function drawEngagement(gd, sim) {
  const e = sim.trajectory.earth;
  const traces = [
    { type: 'scatter', mode: 'lines', name: 'pursuer path', x: e.pursuer.x_ft, y: e.pursuer.y_ft, line: { color: '#d62728' } },
    { type: 'scatter', mode: 'lines', name: 'evader path', x: e.evader.x_ft, y: e.evader.y_ft, line: { color: '#1f77b4' } },
    markerTrace('pursuer', e.pursuer, 0, '#d62728'),
    markerTrace('evader', e.evader, 0, '#1f77b4'),
  ];
  return draw(gd, traces, equalAxes('x (ft), earth frame', 'y (ft)'));
}

function markerTrace(name, who, i, color) {
  return { type: 'scatter', mode: 'markers', name, x: [who.x_ft[i]], y: [who.y_ft[i]],
    // Headings from the +x axis, counterclockwise; marker angles run clockwise from up.
    marker: { symbol: 'arrow', size: 16, color, angle: [90 - who.heading_rad[i] * DEG] } };
}

export function moveEngagement(gd, sim, i) {
  const e = sim.trajectory.earth;
  const a = markerTrace('pursuer', e.pursuer, i, ''), b = markerTrace('evader', e.evader, i, '');
  return Plotly.restyle(gd, { x: [a.x, b.x], y: [a.y, b.y], 'marker.angle': [a.marker.angle, b.marker.angle] }, [2, 3]);
}

// ---- Downloads -------------------------------------------------------------------------

const DATA_KEYS = ['x', 'y', 'z', 'i', 'j', 'k', 'surfacecolor'];

/** The plotted data of `gd` as plain JSON: one entry per trace. */
export function tracesJson(gd) {
  return (gd.data || []).map((t) => {
    const o = { type: t.type || 'scatter', name: t.name };
    for (const key of DATA_KEYS) if (t[key] !== undefined) o[key] = Array.from(t[key], (v) => (Array.isArray(v) ? v.slice() : v));
    return o;
  });
}

const csvCell = (v) => (v === undefined || v === null ? '' : typeof v === 'string' ? `"${v.replace(/"/g, '""')}"` : String(v));

/**
 * The plotted data as CSV, one row per point: trace, name, index, x, y, z (a gridded z, of
 * a contour or surface, is one row per grid node with its x and y). A mesh's rows also
 * carry its triangles' vertex indices i, j, k (row n = triangle n).
 */
export function tracesCsv(gd) {
  const rows = [['trace', 'name', 'index', 'x', 'y', 'z', 'i', 'j', 'k'].join(',')];
  (gd.data || []).forEach((t, n) => {
    const name = t.name || t.type;
    const z = t.surfacecolor || t.z;
    if (Array.isArray(z) && Array.isArray(z[0])) {
      let idx = 0;
      z.forEach((row, r) => row.forEach((v, c) => {
        rows.push([n, csvCell(name), idx++, t.x[c], t.y[r], v, '', '', ''].join(','));
      }));
      return;
    }
    const len = Math.max(t.x ? t.x.length : 0, t.i ? t.i.length : 0);
    for (let m = 0; m < len; m++) {
      rows.push([n, csvCell(name), m, t.x && t.x[m], t.y && t.y[m], t.z && t.z[m], t.i && t.i[m], t.j && t.j[m], t.k && t.k[m]]
        .map((v, col) => (col === 1 ? v : v === undefined ? '' : v)).join(','));
    }
  });
  return rows.join('\n') + '\n';
}
