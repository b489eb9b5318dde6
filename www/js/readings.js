// Recorded readings (docs/READINGS.md): a CSV file chosen or dropped on
// the page is observed with the form's scenario; the box above the views
// says what the shown result observed.
import { h, $, replace } from './dom.js';
import { num } from './format.js';
import { state, subscribe } from './state.js';
import { notice } from './notices.js';

/**
 * Wires the readings file input, dropping a file on the page, the
 * estimates' download and the box that follows the result; the commands
 * come from app.js: `run(reason, readings)`, `importScenario(file)`,
 * `exportFile(button, kind, name, type)`.
 */
export function wireReadings({ run, importScenario, exportFile }) {
  subscribe(['result'], renderReadingsInfo);
  $('#import-readings').addEventListener('change', (e) => {
    const file = e.target.files?.[0];
    e.target.value = '';
    if (file) observeFile(file, run);
  });
  // A CSV dropped anywhere on the page: the readings; a JSON: a scenario.
  document.addEventListener('dragover', (e) => {
    if (!e.dataTransfer?.types.includes('Files')) return;
    e.preventDefault();
    document.body.classList.add('dropping');
  });
  document.addEventListener('dragleave', (e) => {
    if (e.relatedTarget == null) document.body.classList.remove('dropping');
  });
  document.addEventListener('drop', (e) => {
    const file = e.dataTransfer?.files?.[0];
    document.body.classList.remove('dropping');
    if (!file) return;
    e.preventDefault();
    if (/\.json$/i.test(file.name)) importScenario(file);
    else observeFile(file, run);
  });
  $('#readings-download').addEventListener('click', (ev) => exportFile(ev.currentTarget, 'history-csv', 'mbkf-estimates.csv', 'text/csv'));
}

/** Reads a readings CSV file and observes it with the form's scenario. */
async function observeFile(file, run) {
  let csv;
  try {
    csv = await file.text();
  } catch (e) {
    notice(`Could not read ${file.name}: ${e.message}.`, 'error');
    return;
  }
  await run('readings', { name: file.name, csv });
}

/** What the shown result observed: the readings file, or nothing for a simulation. */
function renderReadingsInfo() {
  const box = $('#readings-info');
  const r = state.result;
  const info = r?.readings;
  document.body.dataset.source = info ? 'readings' : 'simulation';
  box.hidden = !info;
  if (!info) return;
  const sensors = r.labels.sensors ?? [];
  const counts = info.readings.map((n, i) => `${sensors[i] ?? `sensor ${i}`}: ${n.toLocaleString('en')}`).join(', ');
  const truth = info.truthColumns.length
    ? `truth columns ${info.truthColumns.join(', ')} (RMSE only where the file gives the truth)`
    : 'no truth columns, so no RMSE and no ground truth in the views';
  replace(
    $('#readings-text'),
    h('strong', { text: `Your readings: ${r.readingsFile ?? 'file'}` }),
    h('span', { text: ` — ${info.rows.toLocaleString('en')} rows over ${num(info.duration, 4)} s (readings per sensor: ${counts}); ${truth}.` }),
  );
}
