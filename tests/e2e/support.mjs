// Helpers of the dashboard's end-to-end tests (dashboard, token, compare) and of
// examples/design_study.mjs: a free loopback port, `pkbarrier serve` started and awaited, their
// shared teardown, and synthetic results of the API's shapes for the panel test.
import { spawn } from 'node:child_process';
import net from 'node:net';

/** Closes the browser and stops `pkbarrier serve` (SIGTERM: it drains), waiting for both. */
export async function closeAll(browser, server) {
  if (browser) await browser.close();
  if (server && server.exitCode === null) {
    const exited = new Promise((resolve) => server.once('exit', resolve));
    server.kill('SIGTERM');
    await exited;
  }
}

export function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.on('error', reject);
    s.listen(0, '127.0.0.1', () => { const { port } = s.address(); s.close(() => resolve(port)); });
  });
}

/**
 * Starts `bin serve` on a free loopback port (log level warn) with `dataDir` ('' keeps
 * everything in memory) and `env`, and waits until /readyz answers 200. Resolves to
 * {server (the child process), base (its URL), log() (what it has printed so far)}; rejects
 * with that log, the child killed, when it exits first or is not ready within `readyMs`.
 */
export async function startServe(bin, { dataDir = '', env = process.env, readyMs = 30_000 } = {}) {
  const port = await freePort();
  const base = `http://127.0.0.1:${port}`;
  const server = spawn(bin, ['serve', '--host', '127.0.0.1', '--port', String(port), '--log-level', 'warn',
    '--data-dir', dataDir], { stdio: ['ignore', 'pipe', 'pipe'], env });
  let text = '';
  server.stdout.on('data', (d) => { text += d; });
  server.stderr.on('data', (d) => { text += d; });
  const log = () => text;
  for (const until = Date.now() + readyMs; ;) {
    try { if ((await fetch(`${base}/readyz`)).ok) return { server, base, log }; } catch { /* not listening yet */ }
    if (server.exitCode !== null) throw new Error(`pkbarrier serve exited (${server.exitCode}):\n${text}`);
    if (Date.now() > until) {
      server.kill('SIGKILL');
      throw new Error(`pkbarrier serve not ready at ${base}/readyz within ${readyMs} ms:\n${text}`);
    }
    await new Promise((r) => setTimeout(r, 100));
  }
}

export /**
 * A capture_region result of the contract's shape (api/README.md) for a sphere of radius R
 * in (p, q, ψ·scale): the isosurface a UV sphere of 2·nTheta·nPhi triangles, the values
 * V = r − R on the grid (ψ fastest), and a simulate result on two circles. For the panel
 * test that needs no solver and for a known triangle count.
 */
function syntheticResults(nTheta, nPhi) {
  const R = 3000, scale = 1000, vertices = [], triangles = [];
  for (let a = 0; a <= nTheta; a++) for (let c = 0; c < nPhi; c++) {
    const th = (Math.PI * a) / nTheta, ph = (2 * Math.PI * c) / nPhi;
    vertices.push([R * Math.sin(th) * Math.cos(ph), R * Math.sin(th) * Math.sin(ph), (R * Math.cos(th)) / scale]);
  }
  for (let a = 0; a < nTheta; a++) for (let c = 0; c < nPhi; c++) {
    const i0 = a * nPhi + c, i1 = a * nPhi + ((c + 1) % nPhi);
    triangles.push([i0, i1, i0 + nPhi], [i1, i1 + nPhi, i0 + nPhi]);
  }
  const nx = 41, ny = 61, npsi = 72, dx = 200, dy = 200, dpsi = (2 * Math.PI) / npsi;
  const f = new Float32Array(nx * ny * npsi);
  for (let i = 0; i < nx; i++) for (let j = 0; j < ny; j++) for (let k = 0; k < npsi; k++) {
    f[(i * ny + j) * npsi + k] = Math.hypot(-4000 + i * dx, -6000 + j * dy, (-Math.PI + k * dpsi) * scale) - R;
  }
  const region = {
    schema_version: '1', kind: 'capture_region', status: 'ok', message: '', request: {}, game: {},
    grid: { x_ft: { min: -9000, max: -1000, nodes: nx, spacing: dx }, y_ft: { min: -6000, max: 6000, nodes: ny, spacing: dy },
      psi_rad: { min: -Math.PI, nodes: npsi, spacing: dpsi }, p_offset_ft: 5000 },
    time: { horizon_s: 10, t_reached_s: 10, converged: false, steps: 100 },
    capture_volume_ft2_rad: (4 / 3) * Math.PI * R ** 3 / scale,
    p_axis: { rear_p_ft: -R, front_p_ft: R, heading_band: Array.from({ length: 31 }, (_, n) => {
      const p = -R + (n * 2 * R) / 30, h = Math.sqrt(Math.max(0, R * R - p * p)) / scale;
      return { p_ft: p, heading_min_rad: -h, heading_max_rad: h };
    }) },
    isosurface: { vertices, triangles, triangle_count: triangles.length },
    values: { encoding: 'base64_float32_le', data: Buffer.from(f.buffer).toString('base64') },
  };
  const n = 401, t = Array.from({ length: n }, (_, i) => i * 0.05);
  const circle = (r, w, x0) => ({ x_ft: t.map((s) => x0 + r * Math.cos(w * s)), y_ft: t.map((s) => r * Math.sin(w * s)),
    heading_rad: t.map((s) => w * s + Math.PI / 2) });
  const simulate = {
    schema_version: '1', kind: 'simulate', status: 'ok', message: '', game: {},
    request: { strategies: { pursuer: 'optimal', evader: 'straight' }, horizon_s: 20 },
    outcome: 'captured', capture_time_s: 20,
    trajectory: { t_s: t, ebody: { x_ft: t, y_ft: t, psi_rad: t }, earth: { pursuer: circle(1000, 0.2, 0), evader: circle(800, 0.25, 300) },
      controls: { pursuer_turn_rate_rad_s: t.map(() => 0.2), evader_turn_rate_rad_s: t.map(() => 0.25) } },
  };
  return { region, simulate };
}
