// The analysis of one recording: its bytes streamed through one engine object (`Analysis`, src/analysis.rs),
// results reported as they complete. Runs in the page's worker (bundled with it) and in the npm package's
// streaming helpers (bundled into its analysis.js), so all take the same code path.

import { MSG } from '../shared/messages.js';

// Files are read 4 MiB at a time and decoded 1 MiB at a time, which keeps the decoder's input and output in cache;
// a compressed file 64 KiB at a time, since deflate may expand a thousandfold.
const CHUNK_BYTES = 4 << 20;
const DECODE_BYTES = 1 << 20;
const DECODE_COMPRESSED_BYTES = 64 << 10;
// Records taken through the engines between two progress reports.
const SLICE_RECORDS = 1 << 16;
// Windows and progress go out at most this often, so that a long record's thousands of slices do not become as
// many messages for the page to handle; the whole-record curve less often still.
const REPORT_EVERY_MS = 100;
const OVERALL_EVERY_MS = 300;

// Long analyses hand the event loop back every YIELD_EVERY_MS (`pause`), so that messages (a cancel, a call, a
// debug panic) are handled promptly.
const YIELD_EVERY_MS = 50;

/**
 * The engine's options from the analysis options (MSG.START's): only what the caller set is forwarded, so the
 * defaults are the engine's own.
 */
function engineOptions(options, size) {
  const { columns, parts, bandPorts, bandPort, sharedReads, ...rest } = options;
  const out = { column: columns, sizeBytes: Number.isFinite(size) ? size : undefined };
  if (parts) out.parts = parts;
  for (const [key, value] of Object.entries(rest)) if (value !== null && value !== undefined) out[key] = value;
  return Object.fromEntries(Object.entries(out).filter(([, v]) => v !== undefined));
}

/**
 * Streams `source` ({ name, size, read(start, end) → Promise<Uint8Array>, empty at the end; size may be Infinity
 * for a stream, read then being called with consecutive ranges only}) through an `Analysis` of `api` (the wasm
 * module) and reports with `emit(type, payload)` in the MSG schema; `pause()` → a Promise that yields to the event
 * loop. Resolves to the Analysis, which still answers for its results (fits over another τ range or unit);
 * the caller frees it.
 */
export async function analyseRecording(api, source, options, emit, pause) {
  const parts = options.parts || ['windows', 'overall'];
  const analysis = new api.Analysis(engineOptions(options, source.size));
  try {
    // The preprocessing's passes first, each band reading for itself (sharedReads serves the analysis pass).
    if (analysis.surveying()) await survey(api, analysis, source, emit, pause);
    const bands = bandsOf(options, emit);
    return await stream(api, analysis, bands.source(source), parts, bands, emit, pause);
  } catch (e) {
    analysis.free();
    throw e;
  }
}

/**
 * The passes the preprocessing's fits take (a mean, a drift, an outlier step's median and MAD): the whole file into
 * `analysis` while it is `surveying()`, progress reported with the pass's number (`pass`, from 1).
 */
async function survey(api, analysis, source, emit, pause) {
  if (!Number.isFinite(source.size)) {
    throw new Error('preprocessing steps that fit the whole record (offset, drift, outliers) read the file more than once: a stream cannot be read again; save it to a file first, or keep only the averaging');
  }
  let lastYield = performance.now();
  for (let pass = 1; analysis.surveying(); pass++) {
    for await (const [piece, at] of decodeSteps(analysis, source)) {
      analysis.push(piece);
      if (performance.now() - lastYield >= YIELD_EVERY_MS) {
        lastYield = performance.now();
        emit(MSG.PROGRESS, { bytes: at + piece.length, total: source.size, samples: 0, pass, wasmBytes: api.wasmMemoryBytes() });
        await pause();
      }
    }
    analysis.finish();
  }
}

/**
 * `source` from its start to its end (a stream's size may be unknown, Infinity), as the pieces `analysis` decodes
 * at a time, each with its byte offset: `[piece, at]`. The next read is asked for before this one is decoded, so
 * that the file is read while the engine works.
 */
async function* decodeSteps(analysis, source) {
  let offset = 0;
  const readFrom = (start) => source.read(start, Math.min(start + CHUNK_BYTES, source.size));
  let ahead = readFrom(0);
  for (;;) {
    const bytes = await ahead;
    if (bytes.length === 0) return;
    ahead = readFrom(offset + bytes.length);
    // Settled later: a failure of the piece ahead is reported when the loop awaits it, not as unhandled.
    ahead.catch(() => {});
    for (let at = 0; at < bytes.length;) {
      const piece = bytes.subarray(at, at + (analysis.compressed ? DECODE_COMPRESSED_BYTES : DECODE_BYTES));
      yield [piece, offset + at];
      at += piece.length;
    }
    offset += bytes.length;
  }
}

/**
 * How this worker's DAVAR band meets the others (workerLayout): band 0 collects theirs (`join` them into its
 * analysis as they come, `finished` once each has said done), another band sends its columns (`send`) and then
 * `done` over its port. The last band streams the curves: every other band's record sums reach it through band 0
 * (`share` for band 0's own, the others' passed on as they come), it takes them before each curve (`take`) and
 * waits for all the last ones (`recordsIn`) before the final curves. Alone: none of it. `source(own)` is what the
 * band reads: with `sharedReads`, band 0 reads the file for every band (`readForAll`) and the others take its
 * pieces (`piecesFrom`); else each reads its own.
 */
function bandsOf(options, emit) {
  const [index, count] = options.band || [0, 1];
  const own = (source) => source;
  const nothing = { share() {}, take() {}, recordsIn: Promise.resolve() };
  if (count === 1) return { lead: true, member: false, source: own, join() {}, finished: Promise.resolve(), send: null, done() {}, ...nothing };
  if (index > 0) {
    const port = options.bandPort;
    const curves = index === count - 1;
    const messages = bandMessages(port);
    const records = [];
    let recordsArrived;
    const recordsIn = curves ? new Promise((resolve) => { recordsArrived = resolve; }) : Promise.resolve();
    messages.on(MSG.RECORD, (data) => (data.final ? recordsArrived() : records.push(data)));
    return {
      lead: false,
      member: true,
      source: options.sharedReads ? (source) => piecesFrom(messages, port, source) : own,
      join() {},
      finished: Promise.resolve(),
      send: (channel, { k, tCentre, avar, termsValid }, analysis) => {
        const record = curves ? undefined : analysis.recordSums(channel);
        if (k.length === 0 && !record?.m.length) return;
        port.postMessage({ type: MSG.BAND, band: index, channel, windows: { k, tCentre, avar, termsValid }, record }, [k.buffer, tCentre.buffer, avar.buffer, termsValid.buffer]);
      },
      done: () => port.postMessage({ type: MSG.BAND, band: index, done: true }),
      share() {},
      // Into the analysis once it has started (the others may be ahead of it).
      take(analysis) {
        if (!analysis.meta()) return;
        for (const { band, channel, record } of records.splice(0)) analysis.giveRecord(channel, band, record);
      },
      recordsIn,
    };
  }
  const inbox = [];
  let open = options.bandPorts.length;
  let allDone;
  const finished = new Promise((resolve) => { allDone = resolve; });
  const readers = options.sharedReads ? readForAll(options.bandPorts) : null;
  const curvesPort = options.bandPorts[count - 2];
  options.bandPorts.forEach((port, i) => {
    port.onmessage = ({ data }) => {
      if (data.type === MSG.TAKEN) readers.taken(i, data.piece);
      else if (data.done) {
        if (--open === 0) allDone();
      } else {
        if (data.record) curvesPort.postMessage({ type: MSG.RECORD, band: data.band, channel: data.channel, record: data.record });
        if (data.windows.k.length > 0) inbox.push(data);
      }
    };
  });
  return {
    lead: true,
    member: false,
    source: readers ? readers.source : own,
    // The other bands' windows, into the analysis once it has started (they may be ahead of it).
    join(analysis) {
      if (!analysis.meta()) return;
      for (const { band, channel, windows } of inbox.splice(0)) analysis.joinBand(channel, band, windows);
    },
    finished,
    send: null,
    // Band 0's own record sums to the curves' band; with `last`, once every band has sent its last (`finished`).
    share(analysis, channels, last) {
      for (let channel = 0; channel < channels; channel++) curvesPort.postMessage({ type: MSG.RECORD, band: 0, channel, record: analysis.recordSums(channel) });
      if (last) curvesPort.postMessage({ type: MSG.RECORD, final: true });
    },
    done() {},
    take() {},
    recordsIn: Promise.resolve(),
  };
}

/** Another band's messages from band 0, by type: `on(type, handle)`. */
function bandMessages(port) {
  const handlers = new Map();
  port.onmessage = ({ data }) => handlers.get(data.type)?.(data);
  return { on: (type, handle) => handlers.set(type, handle) };
}

// Pieces band 0 reads ahead of the slowest band that takes them: it waits rather than queue the file in memory.
const PIECES_AHEAD = 2;

/**
 * Band 0's side of a shared read: `source(own)` reads `own` and sends each piece, copied, to every other band
 * (MSG.PIECE), at most PIECES_AHEAD pieces ahead of the last one each has taken (`taken(band, piece)`, from its
 * MSG.TAKEN). One read of the file instead of one per band: a browser's file reads cost CPU in its other processes.
 */
function readForAll(ports) {
  const taken = ports.map(() => -1);
  let advanced = null;
  return {
    taken(band, piece) {
      taken[band] = piece;
      advanced?.();
    },
    source: (own) => {
      let pieces = 0;
      return {
        name: own.name,
        size: own.size,
        read: async (start, end) => {
          const piece = pieces++;
          while (Math.min(...taken) < piece - PIECES_AHEAD) await new Promise((resolve) => { advanced = resolve; });
          let bytes;
          try {
            bytes = await own.read(start, end);
          } catch (e) {
            for (const port of ports) port.postMessage({ type: MSG.PIECE, piece, start, error: e.message });
            throw e;
          }
          for (const port of ports) {
            const copy = bytes.slice();
            port.postMessage({ type: MSG.PIECE, piece, start, bytes: copy }, [copy.buffer]);
          }
          return bytes;
        },
      };
    },
  };
}

/**
 * Another band's side of a shared read: `own` (its name and size) read as the pieces band 0 sends (`messages` of
 * its `port`).
 */
function piecesFrom(messages, port, own) {
  const arrived = [];
  let more = null;
  messages.on(MSG.PIECE, (data) => {
    arrived.push(data);
    more?.();
  });
  return {
    name: own.name,
    size: own.size,
    read: async (start) => {
      while (arrived.length === 0) await new Promise((resolve) => { more = resolve; });
      const { piece, start: at, bytes, error } = arrived.shift();
      port.postMessage({ type: MSG.TAKEN, piece });
      if (error) throw new Error(error);
      if (at !== start) throw new Error(`band 0 sent bytes from ${at} where ${start} was asked for`);
      return new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    },
  };
}

async function stream(api, analysis, source, parts, bands, emit, pause) {
  let lastYield = performance.now();
  const breathe = () => {
    if (performance.now() - lastYield < YIELD_EVERY_MS) return null;
    lastYield = performance.now();
    return pause();
  };
  const windowsPart = parts.includes('windows');
  const overallPart = parts.includes('overall');
  // Another band's windows go to band 0, which reports the whole rows.
  const reportsWindows = windowsPart && bands.lead;
  let channels = 0;
  let lastReport = -Infinity;
  let lastOverall = 0;

  const sendWindows = (last = false) => {
    bands.join(analysis);
    for (let channel = 0; channel < channels; channel++) {
      const windows = analysis.takeWindows(channel);
      if (bands.send) bands.send(channel, windows, analysis);
      else if (windows.count > 0) emit(MSG.WINDOWS, { channel, ...windows });
    }
    bands.share(analysis, channels, last);
  };
  const sendOverall = () => {
    bands.take(analysis);
    // With the IEEE-952 fit over every τ (another τ range is a call away, see worker.js).
    for (let channel = 0; channel < channels; channel++) emit(MSG.OVERALL, { channel, ...analysis.overall(channel), fit: analysis.noiseFit(channel), psd: analysis.psd(channel) });
    lastOverall = Date.now();
  };

  // The decoded records of each piece go through the engines a slice at a time, so that progress and windows
  // flow even when a piece is expensive.
  const work = async (bytesBefore, bytesAfter) => {
    const before = analysis.samples;
    let more = true;
    while (more) {
      more = analysis.work(SLICE_RECORDS);
      if (!channels && analysis.meta()) {
        const meta = analysis.meta();
        channels = meta.channels.length;
        if (reportsWindows) emit(MSG.META, meta);
      }
      if (!channels) break;
      if (performance.now() - lastReport >= REPORT_EVERY_MS) {
        lastReport = performance.now();
        if (windowsPart) sendWindows();
        const through = analysis.samples - before;
        const done = through / Math.max(1, through + analysis.queued);
        emit(MSG.PROGRESS, {
          bytes: bytesBefore + done * (bytesAfter - bytesBefore), total: source.size, samples: analysis.samples,
          wasmBytes: api.wasmMemoryBytes(),
        });
      }
      if (overallPart && Date.now() - lastOverall > OVERALL_EVERY_MS) sendOverall();
      await breathe();
    }
  };

  let end = 0;
  for await (const [piece, at] of decodeSteps(analysis, source)) {
    analysis.push(piece);
    end = at + piece.length;
    await work(at, end);
  }
  analysis.finish();
  await work(end, end);
  if (!channels) throw new Error(`${source.name} holds no samples`);
  if (windowsPart) {
    // Band 0's last whole rows once every band has sent its last columns.
    await bands.finished;
    sendWindows(true);
    bands.done();
  }
  if (overallPart) {
    await bands.recordsIn;
    sendOverall();
  }
  const events = Array.from({ length: channels }, (_, channel) => analysis.events(channel));
  const lost = overallPart ? events.map((e) => onlyLost(e)) : [];
  const reported = bands.member ? parts.filter((p) => p !== 'windows') : parts;
  const preprocessed = Array.from({ length: channels }, (_, channel) => analysis.preprocessLog(channel));
  emit(MSG.DONE, { parts: reported, report: analysis.report(), samples: analysis.samples, events, lost, preprocessed, passes: analysis.surveyPasses, wasmBytes: api.wasmMemoryBytes() });
  return analysis;
}

/** The lost-data runs of a channel's events. */
function onlyLost(events) {
  const keep = events.kind.map((k) => k === 'lost data');
  const pick = (a) => a.filter((_, i) => keep[i]);
  return { start: pick(events.start), end: pick(events.end), kind: pick(events.kind), strength: pick(events.strength) };
}

export function transferables(obj) {
  return Object.values(obj).filter((v) => ArrayBuffer.isView(v)).map((v) => v.buffer);
}

/** Posts a result to whoever started the worker, moving its typed arrays rather than copying them. */
export function post(type, payload = {}) {
  self.postMessage({ type, ...payload }, transferables(payload));
}

// Worker helpers. `pause`: a MessageChannel round trip, which is not clamped like setTimeout (made on first use,
// since an open port would keep a Node process alive).
let yieldChannel = null;
const yieldQueue = [];
export function pause() {
  if (!yieldChannel) {
    yieldChannel = new MessageChannel();
    yieldChannel.port1.onmessage = () => yieldQueue.shift()();
  }
  return new Promise((resolve) => {
    yieldQueue.push(resolve);
    yieldChannel.port2.postMessage(null);
  });
}

/**
 * A File or Blob as analyseRecording reads it; a file that changes or goes away while it is read says so.
 * `readViaPage(start, end)`, where given, takes over when this worker is refused the file at its first byte (WebKit
 * does that to a page's worker reading from disk, while the page itself may read it).
 */
export function blobSource(file, readViaPage) {
  const name = file.name || 'the recording';
  let viaPage = false;
  const readHere = async (start, end) => new Uint8Array(await file.slice(start, end).arrayBuffer());
  return {
    name,
    size: file.size,
    read: async (start, end) => {
      try {
        if (!viaPage) {
          try {
            return await readHere(start, end);
          } catch (e) {
            if (start !== 0 || !readViaPage) throw e;
            viaPage = true;
          }
        }
        return await readViaPage(start, end);
      } catch (e) {
        if (start === 0) throw new Error(`${name} could not be read (${e.name || 'read error'}): this browser does not let the page read a file from disk; open the page in Chromium or Firefox, or serve it over http.`);
        throw new Error(`${name} could not be read from byte ${start.toLocaleString('en')}: it changed, moved or went away while it was being read (${e.name || 'read error'}). What was computed up to there is kept.`);
      }
    },
  };
}
