// The Live source's recording: the readings as they were applied (the
// readings format of docs/READINGS.md, so the file can be observed again
// in batch) and the estimates (the columns of `mbkf observe --follow`),
// kept as a Blob a chunk (the page's heap stays flat over a long stream)
// and, for a closed tab, copied chunk by chunk to IndexedDB (store.js),
// which the next visit offers (docs/PLAYGROUND.md, "The Live source").
import { deleteRecording, holdLock, putChunk, recordingParts } from './store.js';

// A chunk is written when this much text is pending (and when the stream ends).
const CHUNK_CHARS = 64 * 1024;
// The pending tail is copied at most this often between chunks (a tab killed without `pagehide` loses less).
const TAIL_MS = 1000;

export class Recorder {
  constructor() {
    // The recording so far as Blobs, a chunk each (the browser may keep a large Blob out of the page's memory), and the lines not yet in one.
    this.blobs = { readings: [], estimates: [] };
    this.pending = { r: [], e: [], chars: 0 };
    this.headers = ['', ''];
    this.rows = 0;
    this.startedAt = new Date().toISOString();
    this.id = `${this.startedAt}-${Math.random().toString(36).slice(2, 8)}`;
    // The closed-tab copy: the next chunk's index, the readings rows in the chunks before it, whether it goes on.
    this.chunks = 0;
    this.rowsInChunks = 0;
    this.copying = true;
    this.copiedAt = 0;
    /** Called once with a sentence when the copy stops (a full storage); the recording in memory goes on. */
    this.onCopyStopped = null;
  }

  /** The two files' header rows; starts the closed-tab copy. */
  begin(readingsHeader, estimatesHeader) {
    this.headers = [readingsHeader, estimatesHeader];
    this.blobs = { readings: [new Blob([`${readingsHeader}\n`])], estimates: [new Blob([`${estimatesHeader}\n`])] };
    holdLock(this.id);
    this.copy(null);
  }

  /** A tick's lines, a chunk each CHUNK_CHARS however long the tick: the copy's transactions stay small, so a full storage stops it near where it filled. */
  add(readings, estimates) {
    for (const l of readings) {
      this.pending.r.push(l);
      this.pending.chars += l.length;
      this.rows++;
      if (this.pending.chars >= CHUNK_CHARS) this.flush();
    }
    for (const l of estimates) {
      this.pending.e.push(l);
      this.pending.chars += l.length;
      if (this.pending.chars >= CHUNK_CHARS) this.flush();
    }
    if (this.pending.chars && performance.now() - this.copiedAt > TAIL_MS) this.keepTail();
  }

  /** The pending lines as one chunk: a Blob of each file, and the closed-tab copy's next chunk. */
  flush() {
    const { r, e, chars } = this.pending;
    if (!chars) return;
    this.pending = { r: [], e: [], chars: 0 };
    const readings = r.length ? `${r.join('\n')}\n` : '';
    const estimates = e.length ? `${e.join('\n')}\n` : '';
    if (readings) this.blobs.readings.push(new Blob([readings]));
    if (estimates) this.blobs.estimates.push(new Blob([estimates]));
    this.copy({ index: this.chunks, readings, estimates, rows: r.length });
    this.chunks++;
    this.rowsInChunks += r.length;
  }

  /** Copies the pending lines as the next chunk so far (that chunk, once complete, overwrites it): on `pagehide`, on a hidden tab. */
  keepTail() {
    const { r, e, chars } = this.pending;
    if (!chars) return;
    const join = (lines) => (lines.length ? `${lines.join('\n')}\n` : '');
    this.copy({ index: this.chunks, readings: join(r), estimates: join(e), rows: r.length });
  }

  /**
   * Writes a chunk (or, with null, the recording's record alone) to the
   * copy. Transactions run in the order they are made, so a failed one is
   * followed by one that deletes its chunk and those after it: the copy
   * stays the recording's first rows, with no hole.
   */
  copy(chunk) {
    if (!this.copying) return;
    this.copiedAt = performance.now();
    const before = this.rowsInChunks;
    const [readingsHeader, estimatesHeader] = this.headers;
    const meta = { id: this.id, startedAt: this.startedAt, readingsHeader, estimatesHeader, rows: before + (chunk?.rows ?? 0) };
    putChunk(meta, chunk, (error) => {
      if (!error || !this.copying) return;
      this.copying = false;
      const index = chunk?.index ?? 0;
      putChunk({ ...meta, rows: before }, null, () => {}, index);
      const why = error.name === 'QuotaExceededError' ? 'the storage is full' : `the storage refused it (${error.message || error.name})`;
      this.onCopyStopped?.(
        `The closed-tab copy stopped at ${before.toLocaleString('en')} rows: ${why}. The recording goes on in this tab: save it before closing the tab.`,
      );
    });
  }

  /** Deletes the closed-tab copy (the files were saved). */
  forget() {
    this.copying = false;
    return deleteRecording(this.id);
  }

  /** The two files so far, as Blobs. */
  files() {
    this.flush();
    return recordingFiles(this.blobs.readings, this.blobs.estimates, this.startedAt);
  }
}

export function recordingFiles(readings, estimates, startedAt) {
  const stamp = startedAt.replace(/[:.]/g, '-').slice(0, 19);
  return [
    { name: `mbkf-live-readings-${stamp}.csv`, blob: new Blob(readings, { type: 'text/csv' }), what: 'readings' },
    { name: `mbkf-live-estimates-${stamp}.csv`, blob: new Blob(estimates, { type: 'text/csv' }), what: 'estimates' },
  ];
}

/** A kept recording's (store.js keptRecordings) two files, exactly as recorded. */
export async function keptFiles(meta) {
  const { readings, estimates } = await recordingParts(meta);
  return recordingFiles(readings, estimates, meta.startedAt);
}
