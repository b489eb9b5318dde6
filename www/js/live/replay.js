// The Live source "Replay a file in real time": a readings CSV (or JSON
// lines) sent line by line at its own times, `speed` times as fast, then
// the line `end`. The same lines as a rig would send, so the page's
// estimates equal the batch observer's on the file (docs/API.md,
// "`class LiveObserver`").

const TICK_MS = 20;

/** The time of a line (its first cell, or a JSON object's t), or null for a header or a blank line. */
function lineTime(line) {
  const s = line.trim();
  if (s.startsWith('{')) {
    try {
      const t = JSON.parse(s).t;
      return typeof t === 'number' ? t : null;
    } catch {
      return null;
    }
  }
  const t = Number(s.split(',', 1)[0]);
  return s && Number.isFinite(t) ? t : null;
}

/** A source replaying `text` (named `name`) at `speed` times real time. */
export function replaySource(text, name, speed = 1) {
  return {
    label: `the file ${name}`,
    silence: 'the file has a pause in its times',
    start(sink) {
      const lines = text.split(/\r?\n/);
      let i = 0;
      const t0 = performance.now();
      // A line without a time of its own (the header) goes with the next.
      const due = (elapsed) => {
        while (i < lines.length) {
          const t = lineTime(lines[i]);
          if (t !== null && t > elapsed) return;
          sink.line(lines[i++]);
        }
        sink.line('end');
        clearInterval(timer);
      };
      const timer = setInterval(() => due(((performance.now() - t0) / 1000) * speed), TICK_MS);
      return { stop: () => clearInterval(timer) };
    },
  };
}
