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
