// The playground page's start-up: the API's metadata from the meta worker,
// the scenario and view from the URL, the form, the wiring of every part
// of the page (one module each, see docs/PLAYGROUND.md, "How it is
// built"), then the first run. The parts show the state's keys they
// subscribe to (state.js); the commands that cross parts (run, load a
// scenario, import and export files) are put together here and handed to
// the parts that trigger them, so that no part imports another in a loop.
import { $ } from './dom.js';
import { normalizeMeta } from './meta.js';
import { Controls } from './controls.js';
import { clone, decodeScenario, rawParam, readParams } from './scenario.js';
import { EMBED, metaWorker, perf, query, setAutorun, setControls, setPageState, state, update } from './state.js';
import { DEFAULT_VIEW, VIEWS, isView, viewTitle } from './views/index.js';
import { buildTabs, showView } from './tabs.js';
import { checkForm, formChanged, loadScenario, setFormScenario, validate, wireForm } from './form.js';
import { run, runWhenVisible, wireRuns } from './runs.js';
import { followHash, forgetLink, keepLink, linkNotice, wireUrl } from './url.js';
import { wireReadings } from './readings.js';
import { wireLive } from './live/panel.js';
import { exportFile, importScenario, wireShare } from './share.js';
import { wireSummary } from './summary.js';
import { fatal, setStatus } from './notices.js';
import { paintMethodColors } from './plot.js';
import { openEditor } from './editor/panel.js';
import { wireDrawer, wireTheme } from './drawer.js';
import { wireGlossary } from './glossary.js';
import { ObservabilityNote, wireSensorObservability } from './observability.js';
import { wireTuneOffer } from './tune.js';

/** The commands that cross the page's parts. */
const commands = {
  run,
  // A scenario the user chose (an example, Reset, a file, the URL): it replaces any link kept.
  load: (scenario) => {
    forgetLink();
    loadScenario(scenario);
  },
  importScenario: (file) => importScenario(file, commands.load),
  exportFile,
  showView,
  // After the editor's Use: the tuning of the drawn linkage's methods, under the run bar.
  offerTuning: () => {},
};

setPageState('booting');
setAutorun(false);
wireTheme();

boot().catch((e) => {
  fatal(`The playground could not start: ${e.message}`);
  console.warn(e, e?.stack);
});
followHash(commands);

async function boot() {
  document.body.classList.toggle('embed', EMBED);
  setStatus('Loading the WebAssembly module…');
  const raw = await metaWorker.call('meta');
  const meta = normalizeMeta(raw);
  paintMethodColors(meta.methods.map((m) => m.name));
  const hash = readParams(location.hash);
  const view = query.get('view') ?? hash.get('view');
  update({ meta, view: view && isView(view) ? view : DEFAULT_VIEW });
  // The embed's page heading (visually hidden): the iframe's title, as the Share dialog writes it.
  if (EMBED) $('#embed-title').textContent = `mbkf playground: ${viewTitle(state.view)}`;
  // Each view checks its own parameters when it is drawn (ctx.params).
  const owned = VIEWS.flatMap((v) => v.params ?? []);
  update({ viewParams: Object.freeze(Object.fromEntries(owned.filter((k) => hash.has(k)).map((k) => [k, hash.get(k)]))) });

  let scenario = clone(meta.defaults);
  const s = rawParam(location.hash, 's');
  if (s) {
    try {
      const candidate = decodeScenario(s, meta.defaults);
      const problems = await validate(candidate);
      if (problems.length)
        throw new Error(
          `its scenario is invalid (${problems
            .slice(0, 3)
            .map((p) => `${p.path || 'scenario'}: ${p.message}`)
            .join('; ')}${problems.length > 3 ? '; …' : ''})`,
        );
      scenario = candidate;
    } catch (e) {
      keepLink(s, scenario);
      linkNotice(s, e, 'Showing the paper’s default scenario instead.');
    }
  }

  const sensorNote = new ObservabilityNote({ id: 'sensor-observability' });
  const controls = new Controls($('#controls-form'), meta, {
    onChange: (_scenario, local) => formChanged(local),
    onRandomSeed: () => metaWorker.call('randomSeed').catch(() => Math.floor(Math.random() * 2 ** 32)),
    expandSensors: (scenario) => metaWorker.call('sensorSpecs', { scenario }),
    onEditMechanism: EMBED ? null : () => openEditor(commands),
    sensorNote: sensorNote.el,
  });
  setControls(controls);
  setFormScenario(scenario);
  wireForm(commands);
  wireDrawer();
  wireGlossary();
  wireSensorObservability(sensorNote);
  wireRuns();
  wireShare(commands);
  wireReadings(commands);
  wireLive();
  wireSummary();
  if (!EMBED) commands.offerTuning = wireTuneOffer($('#tune-offer-box'));
  buildTabs();
  wireUrl();
  await checkForm();
  perf.ready = true;
  perf.readyAt = Math.round(performance.now());
  setPageState('ready');
  if (EMBED && query.get('autorun') === '0') {
    setStatus('Press Run to compute.');
    return;
  }
  if (EMBED) runWhenVisible();
  else run('initial');
}
