// Sharing and files: the share dialog (the link in its compact and its
// readable JSON form, and the embed code), the scenario as a JSON file out
// and in, and the shown result's downloads (formatted in the meta worker,
// export.js).
import { h, $, download } from './dom.js';
import { isObject, scenarioOver } from './scenario.js';
import { metaWorker, state } from './state.js';
import { VIEWS, viewTitle } from './views/index.js';
import { shareUrl } from './url.js';
import { notice } from './notices.js';

/**
 * Wires Share, the dialog's copy buttons, the scenario's export and import
 * (`importScenario(file)`, app.js's command), and the result's downloads.
 */
export function wireShare({ importScenario }) {
  $('#share').addEventListener('click', () => openShare());
  for (const [btn, field] of [
    ['#copy-link', '#share-link'],
    ['#copy-json-link', '#share-json-link'],
    ['#copy-embed', '#embed-code'],
  ]) {
    document.querySelector(btn)?.addEventListener('click', async (e) => {
      const text = $(field).value;
      const b = e.currentTarget;
      try {
        await navigator.clipboard.writeText(text);
        b.textContent = 'Copied ✓';
      } catch {
        $(field).select();
        b.textContent = 'Selected: press Ctrl+C';
      }
      setTimeout(() => (b.textContent = 'Copy'), 2000);
    });
  }
  $('#export-scenario').addEventListener('click', () => {
    const s = state.submitted ?? state.scenario;
    download(new Blob([`${JSON.stringify(s, null, 2)}\n`], { type: 'application/json' }), 'mbkf-scenario.json');
  });
  $('#import-scenario').addEventListener('change', (e) => {
    const file = e.target.files?.[0];
    e.target.value = '';
    if (file) importScenario(file);
  });
  for (const [id, kind, name, type] of [
    ['export-json', 'json', 'mbkf-results.json', 'application/json'],
    ['export-summary', 'summary-csv', 'mbkf-summary.csv', 'text/csv'],
    ['export-history', 'history-csv', 'mbkf-histories.csv', 'text/csv'],
  ]) {
    $(`#${id}`).addEventListener('click', (ev) => exportFile(ev.currentTarget, kind, name, type));
  }
}

function openShare() {
  const dlg = $('#share-dialog');
  const link = shareUrl();
  const viewSel = $('#embed-view');
  if (!viewSel.options.length) for (const v of VIEWS) viewSel.append(h('option', { value: v.id, text: v.title }));
  viewSel.value = state.view;
  const update = () => {
    const src = shareUrl({ embed: true, view: viewSel.value });
    const title = `mbkf playground: ${viewTitle(viewSel.value)}`;
    $('#embed-code').value = `<iframe src="${attr(src)}" title="${attr(title)}" width="100%" height="560" style="border:0" loading="lazy"></iframe>`;
  };
  $('#share-link').value = link;
  $('#share-json-link').value = shareUrl({ json: true });
  for (const f of [$('#share-link'), $('#share-json-link'), $('#embed-code')]) f.onfocus = () => f.select();
  update();
  viewSel.onchange = update;
  dlg.showModal();
}

const attr = (s) => s.replace(/&/g, '&amp;').replace(/"/g, '&quot;').replace(/</g, '&lt;');

/** Loads a scenario JSON file (a diff from the defaults, or a whole scenario) into the form with `load(scenario)`. */
export async function importScenario(file, load) {
  try {
    if (file.size > 1 << 20) throw new Error('the file is larger than 1 MB');
    const parsed = JSON.parse(await file.text());
    if (!isObject(parsed)) throw new Error('it is not a JSON object');
    load(scenarioOver(state.meta.defaults, parsed));
    notice(`Loaded ${file.name}.`, 'info');
  } catch (err) {
    notice(`Could not open ${file.name}: ${err.message}.`, 'error');
  }
}

/** Formats an export of the shown result in a worker and downloads it (`btn` is disabled meanwhile). */
export async function exportFile(btn, kind, name, type) {
  if (!state.result) return;
  btn.disabled = true;
  try {
    const text = await metaWorker.call('exportFile', { kind, result: state.result });
    download(new Blob([text], { type }), name);
  } catch (e) {
    notice(`Export failed: ${e.message}`, 'error');
  } finally {
    btn.disabled = false;
  }
}
