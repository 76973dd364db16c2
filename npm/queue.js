// The streaming helpers' shared parts: option normalisation and the async iterator of analysis events.

/**
 * The analysis core's options from the helper's (a single `column` or a list). Only what the caller set is
 * passed on: the defaults, and the checks of every value, are the engine's (`new Analysis`).
 */
export function normalise(options) {
  if (!options || typeof options !== 'object') throw new TypeError('analyse: options must be an object');
  const { column, ...rest } = options;
  const known = ['tau0', 'window', 'step', 'taus', 'gaps', 'minCoverage', 'format', 'channels', 'timeColumn', 'input', 'entry', 'estimator', 'curves'];
  const unknown = Object.keys(rest).filter((k) => !known.includes(k));
  if (unknown.length) throw new TypeError(`analyse: unknown option \`${unknown[0]}\``);
  return column === undefined ? rest : { ...rest, columns: Array.isArray(column) ? column : [column] };
}

export function abortError() {
  return new DOMException('the analysis was aborted', 'AbortError');
}

/**
 * A queue of events read as an async iterator: `push` events, then `end()` or `fail(error)`. Events queued before
 * a failure are still delivered; `onReturn` runs when the reader stops early (break out of for-await).
 */
export function eventQueue(onReturn) {
  const events = [];
  const waiting = [];
  let finished = false;
  let failure = null;
  const settle = () => {
    while (waiting.length && (events.length || finished || failure)) {
      const { resolve, reject } = waiting.shift();
      if (events.length) resolve({ value: events.shift(), done: false });
      else if (failure) reject(failure);
      else resolve({ value: undefined, done: true });
    }
  };
  const iterator = {
    [Symbol.asyncIterator]() {
      return iterator;
    },
    next: () => new Promise((resolve, reject) => {
      waiting.push({ resolve, reject });
      settle();
    }),
    return: async () => {
      if (!finished && !failure) onReturn();
      finished = true;
      failure = null;
      events.length = 0;
      settle();
      return { value: undefined, done: true };
    },
  };
  return {
    iterator,
    push(event) {
      if (!finished && !failure) events.push(event);
      settle();
    },
    end() {
      finished = true;
      settle();
    },
    fail(error) {
      if (!finished && !failure) failure = error;
      settle();
    },
  };
}

/** The analysis parts one worker each runs when the helper splits a recording's analysis between two. */
export const PARTS = [['windows'], ['overall']];

/**
 * Joins the events of the two part workers (PARTS) into the one stream a single worker gives: the META first
 * (the windows part's), curves that arrive before it held back, progress as the windows part reports it, and one
 * DONE once both are done, with both parts' episodes in the single worker's order (stable by start) and the
 * engine memory of both. `push` gets each joined event; returns `(part, event)` to feed.
 */
export function joinParts(push) {
  let meta = false;
  const early = [];
  const done = [];
  const memory = [0, 0];
  return (part, event) => {
    if (event.wasmBytes !== undefined) memory[part] = event.wasmBytes;
    const wasmBytes = memory[0] + memory[1];
    switch (event.type) {
      case 'meta':
        meta = true;
        push(event);
        early.splice(0).forEach(push);
        break;
      case 'overall':
        if (meta) push(event);
        else early.push(event);
        break;
      case 'progress':
        if (part === 0) push({ ...event, wasmBytes });
        break;
      case 'done': {
        done[part] = event;
        if (!done[0] || !done[1]) break;
        const [windows, overall] = done;
        const events = windows.events.map((e, channel) => mergeEvents(e, overall.events[channel]));
        push({ ...windows, parts: ['windows', 'overall'], events, lost: overall.lost, wasmBytes });
        break;
      }
      default:
        push(event);
    }
  };
}

/** Two channels' episode columns as one, ordered by start (ties: `a`'s first, as the engine orders them). */
function mergeEvents(a, b) {
  const rows = [a, b].flatMap((e) => Array.from(e.start, (start, i) => ({ e, i, start })));
  rows.sort((x, y) => x.start - y.start);
  return {
    start: Float64Array.from(rows, (r) => r.e.start[r.i]),
    end: Float64Array.from(rows, (r) => r.e.end[r.i]),
    kind: rows.map((r) => r.e.kind[r.i]),
    strength: Float64Array.from(rows, (r) => r.e.strength[r.i]),
  };
}
