// Browser streaming helper: the analysis of a File or Blob in module workers (stream-worker.js), as an async
// iterator of events: a worker per core, split as the davar page splits it (splitOptions). The workers run the
// same analysis code as the page.
import { abortError, eventQueue, joinParts, normalise, splitOptions } from './queue.js';

export function analyse(source, options, { signal, workers = navigator.hardwareConcurrency || 1 } = {}) {
  if (!(source instanceof Blob)) throw new TypeError('analyse: in a browser the source must be a File or Blob');
  if (!Number.isInteger(workers) || workers < 1) throw new TypeError(`analyse: workers must be a whole number of at least 1 (got ${workers})`);
  const settings = normalise(options);
  const split = splitOptions(settings, workers);
  const threads = split.map(() => new Worker(new URL('./stream-worker.js', import.meta.url), { type: 'module' }));
  const stop = () => {
    threads.forEach((w) => w.terminate());
    signal?.removeEventListener('abort', abort);
  };
  const queue = eventQueue(stop);
  const abort = () => {
    stop();
    queue.fail(abortError());
  };
  const deliver = (event) => {
    queue.push(event);
    if (event.type === 'done') {
      stop();
      queue.end();
    }
  };
  const join = split.length > 1 ? joinParts(split.length, deliver) : (_, event) => deliver(event);
  threads.forEach((worker, part) => {
    worker.onmessage = ({ data }) => {
      if (data.type !== 'error') return join(part, data);
      stop();
      queue.fail(new Error(data.message));
    };
    worker.onerror = (event) => {
      event.preventDefault();
      stop();
      queue.fail(new Error(`the analysis worker failed: ${event.message || 'unknown error'}`));
    };
  });
  if (signal?.aborted) abort();
  else {
    signal?.addEventListener('abort', abort, { once: true });
    threads.forEach((worker, part) => worker.postMessage({ source, options: split[part].options }, split[part].transfer));
  }
  return queue.iterator;
}
