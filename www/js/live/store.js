// The Live recording's closed-tab copy in IndexedDB (docs/PLAYGROUND.md,
// "The Live source"): a record a recording (its headers, when it started,
// the rows stored) and a record a chunk, keyed by the recording's id and
// the chunk's index, so that the copy holds as much as the origin's quota
// (a share of the disk), not localStorage's 5 MB. Every failure is a
// value: the callers go on without the copy.

const DB_NAME = 'mbkf-live';
const RECORDINGS = 'recordings';
const CHUNKS = 'chunks';
// A recording's lock while its tab is open, so that another tab does not offer it as a closed tab's.
const LOCK_PREFIX = 'mbkf-live-recording:';

let opened = null;
let db = null;

/** The database, opened once; resolves null where IndexedDB is missing or refused. */
export function openStore() {
  opened ??= new Promise((resolve) => {
    let req;
    try {
      req = indexedDB.open(DB_NAME, 1);
    } catch {
      resolve(null);
      return;
    }
    req.onupgradeneeded = () => {
      req.result.createObjectStore(RECORDINGS, { keyPath: 'id' });
      req.result.createObjectStore(CHUNKS, { keyPath: ['id', 'index'] });
    };
    req.onsuccess = () => {
      db = req.result;
      resolve(db);
    };
    req.onerror = () => resolve(null);
    req.onblocked = () => resolve(null);
  });
  return opened;
}

/** The chunks of recording `id` from index `from` to the last. */
const chunkRange = (id, from = 0) => IDBKeyRange.bound([id, from], [id, Number.MAX_SAFE_INTEGER]);

/**
 * Writes the recording's record and, with `chunk` ({index, readings,
 * estimates, rows}), that chunk in one transaction, or with
 * `truncateFrom` deletes the chunks from that index on; calls
 * `done(null)` once it is committed or `done(error)`. Synchronous when
 * the database is open (a `pagehide` handler's write must be issued
 * before the page goes).
 */
export function putChunk(meta, chunk, done, truncateFrom = null) {
  const write = (d) => {
    if (!d) return done(new Error('IndexedDB is not available'));
    try {
      const tx = d.transaction([RECORDINGS, CHUNKS], 'readwrite');
      tx.oncomplete = () => done(null);
      tx.onabort = () => done(tx.error ?? new Error('the write was aborted'));
      tx.objectStore(RECORDINGS).put(meta);
      if (chunk) tx.objectStore(CHUNKS).put({ id: meta.id, ...chunk });
      if (truncateFrom !== null) tx.objectStore(CHUNKS).delete(chunkRange(meta.id, truncateFrom));
      tx.commit?.();
    } catch (e) {
      done(e);
    }
  };
  if (db) write(db);
  else openStore().then(write);
}

/** Deletes recording `id` and its chunks; resolves when done (or failed: nothing to report then). */
export async function deleteRecording(id) {
  const d = await openStore();
  if (!d) return;
  await new Promise((resolve) => {
    try {
      const tx = d.transaction([RECORDINGS, CHUNKS], 'readwrite');
      tx.oncomplete = resolve;
      tx.onabort = resolve;
      tx.objectStore(RECORDINGS).delete(id);
      tx.objectStore(CHUNKS).delete(chunkRange(id));
    } catch {
      resolve();
    }
  });
  releaseLock(id);
}

/** The recordings a closed tab left (none of an open tab's), oldest first: [{id, startedAt, rows, readingsHeader, estimatesHeader}]. */
export async function keptRecordings() {
  const d = await openStore();
  if (!d) return [];
  const all = await request(() => d.transaction(RECORDINGS).objectStore(RECORDINGS).getAll()).catch(() => []);
  const held = await heldLocks();
  return all.filter((r) => !held.has(r.id)).sort((a, b) => a.startedAt.localeCompare(b.startedAt));
}

/** A kept recording's two files' parts (Blobs, a chunk each, after the header), in the chunks' order. */
export async function recordingParts(meta) {
  const d = await openStore();
  const readings = [new Blob([`${meta.readingsHeader}\n`])];
  const estimates = [new Blob([`${meta.estimatesHeader}\n`])];
  if (!d) return { readings, estimates };
  await new Promise((resolve, reject) => {
    const req = d.transaction(CHUNKS).objectStore(CHUNKS).openCursor(chunkRange(meta.id));
    req.onsuccess = () => {
      const cursor = req.result;
      if (!cursor) return resolve();
      // A Blob a chunk: the strings can go as the cursor moves on.
      if (cursor.value.readings) readings.push(new Blob([cursor.value.readings]));
      if (cursor.value.estimates) estimates.push(new Blob([cursor.value.estimates]));
      cursor.continue();
    };
    req.onerror = () => reject(req.error);
  });
  return { readings, estimates };
}

function request(make) {
  return new Promise((resolve, reject) => {
    try {
      const req = make();
      req.onsuccess = () => resolve(req.result);
      req.onerror = () => reject(req.error);
    } catch (e) {
      reject(e);
    }
  });
}

const releases = new Map();

/** Holds recording `id`'s lock until it is deleted or the tab closes (Web Locks; nothing where they are missing). */
export function holdLock(id) {
  if (!navigator.locks || releases.has(id)) return;
  navigator.locks.request(`${LOCK_PREFIX}${id}`, () => new Promise((release) => releases.set(id, release))).catch(() => {});
}

function releaseLock(id) {
  releases.get(id)?.();
  releases.delete(id);
}

async function heldLocks() {
  try {
    const { held = [] } = (await navigator.locks?.query()) ?? {};
    return new Set(held.filter((l) => l.name?.startsWith(LOCK_PREFIX)).map((l) => l.name.slice(LOCK_PREFIX.length)));
  } catch {
    return new Set();
  }
}
