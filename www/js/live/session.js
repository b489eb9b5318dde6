// One Live stream on the page's thread: the source's text split into
// lines and sent to the live worker in batches (worker.js), the
// recording, the silence watchdog and the end of the stream. The page's
// thread only moves text and draws; the observer runs in the worker.
import { Recorder } from './recorder.js';

const WORKER_URL = new URL('./worker.js', import.meta.url);
// Lines are sent to the worker at most this often (a tick of the plots).
const BATCH_MS = 50;

/**
 * `start(sink)` of a source opens it and returns {stop()}; the sink is
 * {text(chunk), line(line), ended(message)}: text may hold partial lines,
 * `ended` is a disconnect (the message says why). The callbacks:
 * onStarted(info), onTick(tick), onMessage(text, kind), onClosed(closed).
 */
export class LiveSession {
  constructor({ scenario, method, source, silenceSeconds = 2, onStarted, onTick, onMessage, onClosed }) {
    this.callbacks = { onStarted, onTick, onMessage, onClosed };
    this.source = source;
    this.silenceMs = silenceSeconds * 1000;
    this.recorder = new Recorder();
    this.queue = [];
    this.partial = '';
    this.timer = 0;
    this.state = 'starting';
    this.lastLineAt = performance.now();
    this.silent = false;
    this.worker = new Worker(WORKER_URL, { type: 'module', name: 'mbkf-live' });
    this.worker.onmessage = ({ data }) => this.receive(data);
    this.worker.onerror = (e) => {
      e.preventDefault?.();
      this.fail(`the live worker failed: ${e.message || 'see the console'}`);
    };
    this.worker.postMessage({ op: 'start', scenario, method });
  }

  async open() {
    const sink = {
      text: (chunk) => this.text(chunk),
      line: (line) => this.line(line),
      ended: (message) => this.disconnected(message),
    };
    try {
      this.handle = await this.source.start(sink);
    } catch (e) {
      this.fail(e instanceof Error ? e.message : String(e));
      return;
    }
    if (this.state === 'starting') this.state = 'running';
    this.watchdog = setInterval(() => this.checkSilence(), 250);
  }

  text(chunk) {
    const parts = (this.partial + chunk).split('\n');
    this.partial = parts.pop();
    for (const p of parts) this.line(p);
  }

  line(line) {
    if (this.state === 'closing' || this.state === 'closed') return;
    this.queue.push(line);
    this.lastLineAt = performance.now();
    if (this.silent) {
      this.silent = false;
      this.callbacks.onMessage?.('', 'silence');
    }
    if (!this.timer) this.timer = setTimeout(() => this.flush(), BATCH_MS);
  }

  flush() {
    this.timer = 0;
    if (!this.queue.length) return;
    this.worker.postMessage({ op: 'lines', lines: this.queue });
    this.queue = [];
  }

  checkSilence() {
    if (this.state !== 'running' || this.silent) return;
    if (performance.now() - this.lastLineAt < this.silenceMs) return;
    this.silent = true;
    this.recorder.flush();
    this.callbacks.onMessage?.(
      `No readings for ${this.silenceMs / 1000} s: ${this.source.silence ?? 'the source sends nothing'}. The recording so far is kept.`,
      'silence',
    );
  }

  receive(data) {
    if (data.op === 'started') {
      this.recorder.begin(data.readingsHeader, data.estimatesHeader);
      this.callbacks.onStarted?.(data);
    } else if (data.op === 'tick' || data.op === 'closed') {
      this.recorder.add(data.readings, data.estimates);
      this.callbacks.onTick?.(data);
      if (data.op === 'closed') this.closed(data);
    } else if (data.op === 'failed') {
      this.fail(data.message);
    }
  }

  /** The source ended by itself (a port that closes, a socket that drops). */
  disconnected(message) {
    if (this.state === 'closing' || this.state === 'closed') return;
    this.callbacks.onMessage?.(`${message} The recording so far is kept.`, 'error');
    this.stop();
  }

  fail(message) {
    this.callbacks.onMessage?.(`${message}. The recording so far is kept.`, 'error');
    this.stop();
    if (this.state !== 'closed') this.closed(null);
  }

  /** Stops the source, applies what is queued and closes the observer (its summary comes with onClosed). */
  stop() {
    if (this.state === 'closing' || this.state === 'closed') return;
    this.state = 'closing';
    clearInterval(this.watchdog);
    try {
      this.handle?.stop();
    } catch {
      /* the source is gone already */
    }
    if (this.partial.trim()) this.queue.push(this.partial);
    this.partial = '';
    clearTimeout(this.timer);
    this.flush();
    this.worker.postMessage({ op: 'close' });
  }

  closed(data) {
    if (this.state === 'closed') return;
    this.state = 'closed';
    clearInterval(this.watchdog);
    try {
      this.handle?.stop();
    } catch {
      /* gone already */
    }
    this.recorder.flush();
    this.worker.terminate();
    this.callbacks.onClosed?.(data);
  }
}
