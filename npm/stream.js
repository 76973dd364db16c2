// Browser streaming helper: the analysis of a File or Blob in a module worker (stream-worker.js), as an async
// iterator of events. The worker runs the same analysis code as the davar page.
import { abortError, eventQueue, normalise } from './queue.js';

export function analyse(source, options, { signal } = {}) {
  if (!(source instanceof Blob)) throw new TypeError('analyse: in a browser the source must be a File or Blob');
  const settings = normalise(options);
  const worker = new Worker(new URL('./stream-worker.js', import.meta.url), { type: 'module' });
  const stop = () => {
    worker.terminate();
    signal?.removeEventListener('abort', abort);
  };
  const queue = eventQueue(stop);
  const abort = () => {
    stop();
    queue.fail(abortError());
  };
  worker.onmessage = ({ data }) => {
    if (data.type === 'error') {
      stop();
      queue.fail(new Error(data.message));
      return;
    }
    queue.push(data);
    if (data.type === 'done') {
      stop();
      queue.end();
    }
  };
  worker.onerror = (event) => {
    event.preventDefault();
    stop();
    queue.fail(new Error(`the analysis worker failed: ${event.message || 'unknown error'}`));
  };
  if (signal?.aborted) abort();
  else {
    signal?.addEventListener('abort', abort, { once: true });
    worker.postMessage({ source, options: settings });
  }
  return queue.iterator;
}
