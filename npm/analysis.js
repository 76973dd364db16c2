// The analysis the davar page's workers run, for the package's streaming helpers: scripts/build-npm.mjs bundles
// this file and the page's modules it names into the package's analysis.js.
export { analyseRecording, blobSource, pause, post, transferables } from '../www/worker/recording.js';
export { MSG, workerLayout } from '../www/shared/messages.js';
