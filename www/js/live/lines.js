// The Live source's lines (docs/READINGS.md, "The format" and "Following a
// stream"): a CSV header then CSV rows, or JSON objects keyed by the same
// names, turned into a time and one value per sensor for
// LiveObserver.push. Pure functions: they run in the live worker.

/**
 * The reader of one stream for the scenario's sensor `labels`. `read(line)`
 * returns {kind: 'blank' | 'header' | 'end'} or {kind: 'row', t, values}
 * (values: one number or null per sensor), and throws an Error naming the
 * column for a line it cannot read (the caller skips and counts it).
 */
export function lineReader(labels) {
  const n = labels.length;
  // A column's name -> the sensor index it fills (-1: a truth column, read past).
  const sensorOf = (name) => {
    const m = /^reading\.(\d+)$/.exec(name);
    if (m && Number(m[1]) < n) return Number(m[1]);
    const j = labels.indexOf(name);
    if (j >= 0) return j;
    if (/^gt\./.test(name)) return -1;
    return undefined;
  };
  let columns = null; // the CSV header's sensor index per column after t
  const cell = (text, name) => {
    const s = text.trim();
    if (s === '') return null;
    const v = Number(s);
    if (!Number.isFinite(v)) throw new Error(`column ${name}: "${s.slice(0, 40)}" is not a number`);
    return v;
  };

  function header(cells) {
    if (cells[0] !== 't') throw new Error(`the header's first column is "${cells[0].slice(0, 40)}", not t`);
    const seen = new Set();
    columns = cells.slice(1).map((name) => {
      const j = sensorOf(name);
      if (j === undefined)
        throw new Error(`the header's column "${name.slice(0, 40)}" is neither a sensor (${labels.join(', ')} or reading.<j>) nor a truth column`);
      if (j >= 0 && seen.has(j)) throw new Error(`the header names sensor ${j} (${labels[j]}) twice`);
      seen.add(j);
      return j;
    });
    const missing = labels.filter((_, j) => !seen.has(j));
    if (missing.length) throw new Error(`the header has no column for ${missing.join(', ')} (add it, empty where there is no reading)`);
  }

  function csvRow(cells) {
    if (cells.length !== columns.length + 1) throw new Error(`${cells.length} cells where the header has ${columns.length + 1}`);
    const t = cell(cells[0], 't');
    if (t === null) throw new Error('column t: empty time');
    const values = new Array(n).fill(null);
    columns.forEach((j, i) => {
      const v = cell(cells[i + 1], j >= 0 ? `reading.${j}` : 'truth');
      if (j >= 0) values[j] = v;
    });
    return { kind: 'row', t, values };
  }

  function jsonRow(line) {
    let obj;
    try {
      obj = JSON.parse(line);
    } catch {
      throw new Error('not a JSON object');
    }
    if (obj == null || typeof obj !== 'object' || Array.isArray(obj)) throw new Error('not a JSON object');
    if (typeof obj.t !== 'number' || !Number.isFinite(obj.t)) throw new Error('field t: not a number');
    const values = new Array(n).fill(null);
    for (const [name, v] of Object.entries(obj)) {
      if (name === 't') continue;
      const j = sensorOf(name);
      if (j === undefined) throw new Error(`field "${name.slice(0, 40)}" is neither a sensor nor a truth column`);
      if (v === null || j < 0) continue;
      if (typeof v !== 'number' || !Number.isFinite(v)) throw new Error(`field ${name}: not a number`);
      values[j] = v;
    }
    return { kind: 'row', t: obj.t, values };
  }

  return {
    get hasHeader() {
      return columns !== null;
    },
    read(raw) {
      const line = raw.replace(/^\uFEFF/, '').trim();
      if (line === '') return { kind: 'blank' };
      if (line === 'end') return { kind: 'end' };
      if (line.startsWith('{')) return jsonRow(line);
      const cells = line.split(',').map((c) => c.trim().replace(/^"(.*)"$/, '$1'));
      if (columns === null) {
        header(cells);
        return { kind: 'header' };
      }
      return csvRow(cells);
    },
  };
}
