// The Live source's recording: the readings as they were applied (the
// readings format of docs/READINGS.md, so the file can be observed again
// in batch) and the estimates (the columns of `mbkf observe --follow`),
// kept in memory and, as a fallback for a closed tab, in localStorage in
// chunks that the next visit offers (docs/PLAYGROUND.md, "The Live
// source").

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
    this.readings = [];
    this.estimates = [];
    this.pending = { r: [], e: [], chars: 0 };
    this.chunks = 0;
    this.stored = true;
    this.startedAt = new Date().toISOString();
  }

  /** The two files' header rows; forgets a recording the storage still held. */
  begin(readingsHeader, estimatesHeader) {
    this.readings = [readingsHeader];
    this.estimates = [estimatesHeader];
    forgetStored();
    this.write('meta', JSON.stringify({ startedAt: this.startedAt, chunks: 0, readingsHeader, estimatesHeader }));
  }

  add(readings, estimates) {
    this.readings.push(...readings);
    this.estimates.push(...estimates);
    this.pending.r.push(...readings);
    this.pending.e.push(...estimates);
    this.pending.chars += readings.reduce((n, l) => n + l.length, 0) + estimates.reduce((n, l) => n + l.length, 0);
    if (this.pending.chars >= CHUNK_CHARS) this.flush();
  }

  get rows() {
    return Math.max(0, this.readings.length - 1);
  }

  /** Writes the pending text as one chunk (a full storage stops the fallback, not the recording in memory). */
  flush() {
    if (!this.pending.chars || !this.stored) return;
    const i = this.chunks;
    const ok = this.write(`r${i}`, this.pending.r.join('\n')) && this.write(`e${i}`, this.pending.e.join('\n'));
    this.pending = { r: [], e: [], chars: 0 };
    if (!ok) return;
    this.chunks++;
    const [readingsHeader, estimatesHeader] = [this.readings[0], this.estimates[0]];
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

  files() {
    return recordingFiles(this.readings, this.estimates, this.startedAt);
  }
}

function recordingFiles(readings, estimates, startedAt) {
  const stamp = startedAt.replace(/[:.]/g, '-').slice(0, 19);
  return [
    { name: `mbkf-live-readings-${stamp}.csv`, text: `${readings.join('\n')}\n`, what: 'readings' },
    { name: `mbkf-live-estimates-${stamp}.csv`, text: `${estimates.join('\n')}\n`, what: 'estimates' },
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
  const readings = [meta.readingsHeader];
  const estimates = [meta.estimatesHeader];
  for (let i = 0; i < meta.chunks; i++) {
    const r = s.getItem(`${PREFIX}:r${i}`);
    const e = s.getItem(`${PREFIX}:e${i}`);
    if (r) readings.push(r);
    if (e) estimates.push(e);
  }
  return { startedAt: meta.startedAt, files: recordingFiles(readings, estimates, meta.startedAt) };
}

export function forgetStored() {
  const s = storage();
  if (!s) return;
  for (const key of Object.keys(s)) if (key.startsWith(`${PREFIX}:`)) s.removeItem(key);
}
