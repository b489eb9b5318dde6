// The Live source's recording: the readings as they were applied (the
// readings format of docs/READINGS.md, so the file can be observed again
// in batch) and the estimates (the columns of `mbkf observe --follow`),
// kept as a Blob a chunk (the page's heap stays flat over a long stream)
// and, as a fallback for a closed tab, in localStorage in chunks that the
// next visit offers (docs/PLAYGROUND.md, "The Live source").

const PREFIX = 'mbkf-live-recording';
// A chunk is written when this much text is pending (and on pagehide).
const CHUNK_CHARS = 64 * 1024;

const storage = () => {
  try {
    return window.localStorage;
  } catch {
    return null;
  }
};

export class Recorder {
  constructor() {
    // The recording so far as Blobs, a chunk each (the browser may keep a large Blob out of the page's memory), and the lines not yet in one.
    this.blobs = { readings: [], estimates: [] };
    this.pending = { r: [], e: [], chars: 0 };
    this.headers = ['', ''];
    this.rows = 0;
    this.chunks = 0;
    this.stored = true;
    this.startedAt = new Date().toISOString();
  }

  /** The two files' header rows; forgets a recording the storage still held. */
  begin(readingsHeader, estimatesHeader) {
    this.headers = [readingsHeader, estimatesHeader];
    this.blobs = { readings: [new Blob([`${readingsHeader}\n`])], estimates: [new Blob([`${estimatesHeader}\n`])] };
    forgetStored();
    this.write('meta', JSON.stringify({ startedAt: this.startedAt, chunks: 0, readingsHeader, estimatesHeader }));
  }

  add(readings, estimates) {
    const p = this.pending;
    for (const l of readings) {
      p.r.push(l);
      p.chars += l.length;
    }
    for (const l of estimates) {
      p.e.push(l);
      p.chars += l.length;
    }
    this.rows += readings.length;
    if (p.chars >= CHUNK_CHARS) this.flush();
  }

  /** The pending lines as one chunk: a Blob of each file, and the storage's copy (a full storage stops the fallback, not the recording). */
  flush() {
    const { r, e, chars } = this.pending;
    if (!chars) return;
    this.pending = { r: [], e: [], chars: 0 };
    if (r.length) this.blobs.readings.push(new Blob([`${r.join('\n')}\n`]));
    if (e.length) this.blobs.estimates.push(new Blob([`${e.join('\n')}\n`]));
    if (!this.stored) return;
    const i = this.chunks;
    if (!(this.write(`r${i}`, r.join('\n')) && this.write(`e${i}`, e.join('\n')))) return;
    this.chunks++;
    const [readingsHeader, estimatesHeader] = this.headers;
    this.write('meta', JSON.stringify({ startedAt: this.startedAt, chunks: this.chunks, readingsHeader, estimatesHeader }));
  }

  write(key, text) {
    try {
      storage()?.setItem(`${PREFIX}:${key}`, text);
      return true;
    } catch {
      this.stored = false;
      return false;
    }
  }

  /** The two files so far, as Blobs. */
  files() {
    this.flush();
    return recordingFiles(this.blobs.readings, this.blobs.estimates, this.startedAt);
  }
}

function recordingFiles(readings, estimates, startedAt) {
  const stamp = startedAt.replace(/[:.]/g, '-').slice(0, 19);
  return [
    { name: `mbkf-live-readings-${stamp}.csv`, blob: new Blob(readings, { type: 'text/csv' }), what: 'readings' },
    { name: `mbkf-live-estimates-${stamp}.csv`, blob: new Blob(estimates, { type: 'text/csv' }), what: 'estimates' },
  ];
}

/** The recording a closed tab left in the storage, as files, or null. */
export function storedRecording() {
  const s = storage();
  let meta;
  try {
    meta = JSON.parse(s?.getItem(`${PREFIX}:meta`) ?? 'null');
  } catch {
    return null;
  }
  if (!meta?.chunks) return null;
  const readings = [`${meta.readingsHeader}\n`];
  const estimates = [`${meta.estimatesHeader}\n`];
  let rows = 0;
  for (let i = 0; i < meta.chunks; i++) {
    const r = s.getItem(`${PREFIX}:r${i}`);
    const e = s.getItem(`${PREFIX}:e${i}`);
    if (r) {
      readings.push(`${r}\n`);
      rows += r.split('\n').length;
    }
    if (e) estimates.push(`${e}\n`);
  }
  return { startedAt: meta.startedAt, rows, files: recordingFiles(readings, estimates, meta.startedAt) };
}

export function forgetStored() {
  const s = storage();
  if (!s) return;
  for (const key of Object.keys(s)) if (key.startsWith(`${PREFIX}:`)) s.removeItem(key);
}
