// The dashboard's only way to the service: the public HTTP API (api/README.md,
// /openapi.json), the same requests any client makes. No private endpoints.

/** A failed request: `problem` is the RFC 9457 body (with `errors` for a validation problem). */
export class ApiError extends Error {
  constructor(status, problem) {
    super(problem && (problem.detail || problem.title) ? `${problem.title || 'Error'}: ${problem.detail || ''}` : `HTTP ${status}`);
    this.status = status;
    this.problem = problem || {};
  }
}

// The bearer token every request carries when the service has access tokens (README
// "Authentication"); '' for none. Set by the header's field (app.js), kept for the tab only.
let accessToken = '';

/** Sets the token the API calls send as `Authorization: Bearer …` ('' sends none). */
export function setAccessToken(token) { accessToken = String(token || '').trim(); }

/** `init` with the Authorization header when a token is set. */
function withToken(init = {}) {
  if (!accessToken) return init;
  return { ...init, headers: { ...(init.headers || {}), Authorization: `Bearer ${accessToken}` } };
}

async function readBody(res) {
  const text = await res.text();
  try { return text ? JSON.parse(text) : null; } catch { return { detail: text }; }
}

/**
 * Submits one analysis. Resolves to {result} when the service answers at once (a cached
 * result: 200, or 422 with the unsolvable result inside) or {operation} (202 + Location).
 * Rejects with ApiError (400 violations, 429/503 busy, ...).
 */
export async function submitAnalysis(request) {
  const res = await fetch('/v1/analyses', withToken({
    method: 'POST',
    headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify(request),
  }));
  const body = await readBody(res);
  if (res.status === 200) return { result: body };
  if (res.status === 202) return { operation: body, location: res.headers.get('Location') };
  if (res.status === 422 && body && body.result) return { result: body.result };
  throw new ApiError(res.status, body);
}

export async function cancelOperation(name) {
  const res = await fetch(`/v1/${name}:cancel`, withToken({ method: 'POST' }));
  const body = await readBody(res);
  if (!res.ok) throw new ApiError(res.status, body);
  return body;
}

/** The result document of a finished operation (AIP-151: response or error). */
function outcome(op) {
  if (op.error) throw new ApiError(op.error.status || 500, op.error);
  return op.response;
}

/**
 * Follows an operation to its end: its event stream (SSE, /v1/{name}/events) feeds
 * onProgress(fraction, metadata); when the stream is refused (503: too many streams) or
 * breaks, or when a token is set, long-polls GET /v1/{name}?wait=10s instead. Resolves to
 * the result document.
 */
export function followOperation(name, onProgress) {
  return new Promise((resolve, reject) => {
    let settled = false;
    const finish = (op) => {
      if (settled) return;
      settled = true;
      try { resolve(outcome(op)); } catch (e) { reject(e); }
    };
    const poll = async () => {
      try {
        while (!settled) {
          const res = await fetch(`/v1/${name}?wait=10s`, withToken());
          const op = await readBody(res);
          if (!res.ok) throw new ApiError(res.status, op);
          onProgress(op.metadata.progress || 0, op.metadata);
          if (op.done) return finish(op);
        }
      } catch (e) {
        if (!settled) { settled = true; reject(e); }
      }
    };
    // EventSource cannot send an Authorization header: with a token, long-poll.
    if (accessToken || typeof EventSource === 'undefined') return void poll();
    const es = new EventSource(`/v1/${name}/events`);
    es.addEventListener('progress', (ev) => {
      const data = JSON.parse(ev.data);
      onProgress(data.metadata.progress || 0, data.metadata);
    });
    es.addEventListener('done', (ev) => {
      es.close();
      const op = JSON.parse(ev.data);
      onProgress(1, op.metadata);
      finish(op);
    });
    es.onerror = () => {
      // A refused or broken stream: EventSource would retry forever; poll instead.
      es.close();
      if (!settled) poll();
    };
  });
}

/** Runs one analysis to its result document, reporting progress. */
export async function runAnalysis(request, { onOperation, onProgress }) {
  const first = await submitAnalysis(request);
  if (first.result) {
    onProgress(1, { state: 'SUCCEEDED', cached: true });
    return first.result;
  }
  const name = first.operation.name;
  onOperation(name);
  onProgress(first.operation.metadata ? first.operation.metadata.progress || 0 : 0, first.operation.metadata || {});
  if (first.operation.done) return outcome(first.operation);
  return followOperation(name, onProgress);
}

// ---- reading what the service already holds: finished operations, results, batches ------

/** GET of an API path (JSON), with the token; rejects with ApiError. */
async function getJson(path) {
  const res = await fetch(path, withToken({ headers: { Accept: 'application/json' } }));
  const body = await readBody(res);
  if (!res.ok) throw new ApiError(res.status, body);
  return body;
}

/** The result document of `/v1/results/{hash}`. */
export function getResult(hash) { return getJson(`/v1/results/${encodeURIComponent(hash)}`); }

/**
 * The result document of a finished operation, `operations/{id}` or its id alone; one still
 * running is followed to its end (onProgress as followOperation). A succeeded operation whose
 * result the cache gave up (410 result-evicted) is read from /v1/results/{hash} instead.
 */
export async function getOperationResult(idOrName, onProgress = () => {}) {
  const name = String(idOrName).trim().replace(/^\/?(v1\/)?/, '').replace(/^(operations\/)?/, 'operations/');
  const op = await getJson(`/v1/${name}`);
  if (!op.done) return followOperation(name, onProgress);
  if (op.error && op.error.status === 410 && op.metadata && op.metadata.result_hash) return getResult(op.metadata.result_hash);
  return outcome(op);
}

/** The finished, succeeded operations the service lists (GET /v1/operations, up to `pages` pages), newest first. */
export async function listFinishedOperations(pages = 5) {
  const out = [];
  let token = '';
  for (let n = 0; n < pages; n++) {
    const page = await getJson(`/v1/operations?page_size=1000${token ? `&page_token=${encodeURIComponent(token)}` : ''}`);
    for (const op of page.operations || []) if (op.done && op.metadata && op.metadata.state === 'succeeded') out.push(op);
    if (!page.next_page_token) break;
    token = page.next_page_token;
  }
  return out.reverse();
}

/** Submits a batch (a list or a sweep, POST /v1/batches); resolves to the batch resource. */
export async function submitBatch(body) {
  const res = await fetch('/v1/batches', withToken({
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body),
  }));
  const batch = await readBody(res);
  if (res.status !== 202 && res.status !== 200) throw new ApiError(res.status, batch);
  return batch;
}

/** `batches/{id}` from an id, a name or a path. */
export function batchName(idOrName) {
  return String(idOrName).trim().replace(/^\/?(v1\/)?/, '').replace(/^(batches\/)?/, 'batches/');
}

/** The batch resource (GET /v1/batches/{id}). */
export function getBatch(idOrName) { return getJson(`/v1/${batchName(idOrName)}`); }

/**
 * Polls a batch until every item is done, reporting onProgress(batch) each time (at most
 * once a second); resolves to the finished batch.
 */
export async function followBatch(idOrName, onProgress = () => {}) {
  for (;;) {
    const batch = await getBatch(idOrName);
    onProgress(batch);
    if (batch.done) return batch;
    await new Promise((r) => setTimeout(r, 1000));
  }
}

/**
 * The batch's figures of merit (GET /v1/batches/{id}/summary): {batch, columns, rows: [{item,
 * state, status, params: {pointer: value}, summary}]}.
 */
export function getBatchSummary(idOrName) { return getJson(`/v1/${batchName(idOrName)}/summary`); }
