// Node streaming helper: the analysis of a file (path) or Blob in this process, as an async iterator of events,
// with the same analysis code as the davar page. Reads 4 MiB at a time, so a file of any size streams.
import { createRequire } from 'node:module';
import { open } from 'node:fs/promises';
import { basename } from 'node:path';
import { analyseRecording, blobSource } from './analysis.js';
import { abortError, eventQueue, normalise } from './queue.js';

const api = createRequire(import.meta.url)('./node/davar.js');

async function pathSource(path) {
  const handle = await open(path, 'r');
  const { size } = await handle.stat();
  return {
    name: basename(path),
    size,
    read: async (start, end) => {
      const bytes = new Uint8Array(end - start);
      const { bytesRead } = await handle.read(bytes, 0, bytes.length, start);
      return bytes.subarray(0, bytesRead);
    },
    close: () => handle.close(),
  };
}

export function analyse(source, options, { signal } = {}) {
  if (typeof source !== 'string' && !(source instanceof Blob)) {
    throw new TypeError('analyse: in Node the source must be a file path or a Blob');
  }
  const settings = normalise(options);
  let stopped = false;
  const queue = eventQueue(() => {
    stopped = true;
  });
  // Between slices the analysis yields to the event loop; an abort (or an early break) ends it there.
  const pause = () => new Promise((resolve, reject) => setImmediate(() => (stopped || signal?.aborted ? reject(abortError()) : resolve())));
  (async () => {
    if (signal?.aborted) throw abortError();
    const src = typeof source === 'string' ? await pathSource(source) : blobSource(source);
    try {
      await analyseRecording(api, src, settings, (type, payload) => queue.push({ type, ...payload }), pause);
    } finally {
      await src.close?.();
    }
  })().then(() => queue.end(), (e) => queue.fail(e));
  return queue.iterator;
}
