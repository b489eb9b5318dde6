// Observability before a run (docs/ALGORITHMS.md, "Observability"): the
// core's verdict per DOF and method family (wasm `observability`, in the
// meta worker), said in a few plain lines. One note for the three places
// that show it: the sensor field (wireSensorObservability), the linkage
// editor and the Observers view (studyVerdicts). The words are the CLI's
// (`mbkf run`'s line before its tables).
import { h, replace } from './dom.js';
import { num } from './format.js';
import { canonical } from './scenario.js';
import { glossaryButton } from './glossary.js';
import { formIssues, metaWorker, state, subscribe } from './state.js';

// Edits come in bursts (typing, dragging): one check after the last.
const DELAY_MS = 200;
const CACHE_SIZE = 40;
const SHOWN_METHODS = 3;
// The core's family labels (src/trust/observability.rs, Family::label).
const FAMILY_LABELS = { forceStates: 'with force states', forceFree: 'force-free' };

const cache = new Map();

/** The core's observability of `scenario` (a promise; the same scenario is asked once). */
export function observabilityOf(scenario) {
  const key = canonical(scenario);
  let found = cache.get(key);
  if (!found) {
    found = metaWorker.call('observability', { scenario });
    // A failure is not kept: the worker may have been restarted.
    found.catch(() => cache.delete(key));
    if (cache.size >= CACHE_SIZE) cache.delete(cache.keys().next().value);
    cache.set(key, found);
  }
  return found;
}

/** The families the scenario's methods belong to (all of them when it names none), as `mbkf run` prints them. */
function shownFamilies(obs) {
  const chosen = obs.families.filter((f) => f.methods.length > 0);
  return chosen.length ? chosen : obs.families;
}

const reasonsOf = (f) => f.dofs.map((d) => d.reason).filter(Boolean);

/**
 * What a verdict says, without the DOM: `observed` when every DOF of
 * every shown family is; `groups`, the shown families with the same
 * reasons together (one group when they agree), each with its labels,
 * methods, ranks and conditions (one per family) and the reasons of its
 * DOFs not fully observed.
 */
export function verdictSummary(obs) {
  const groups = [];
  for (const f of shownFamilies(obs)) {
    const reasons = reasonsOf(f);
    const rank = `rank ${f.rank} of ${f.states}`;
    const condition = f.condition == null ? 'singular' : `condition ${num(f.condition, 2)}`;
    const same = groups.find((g) => g.reasons.join('\n') === reasons.join('\n'));
    if (same) {
      same.labels.push(FAMILY_LABELS[f.family] ?? f.family);
      same.methods.push(...f.methods);
      same.ranks.push(rank);
      same.conditions.push(condition);
    } else groups.push({ labels: [FAMILY_LABELS[f.family] ?? f.family], methods: [...f.methods], ranks: [rank], conditions: [condition], reasons });
  }
  return { observed: groups.every((g) => g.reasons.length === 0), groups, window: obs.window, readings: obs.readings };
}

const methodsText = (methods) => (methods.length > SHOWN_METHODS ? `${methods.slice(0, SHOWN_METHODS).join(', ')}, …` : methods.join(', '));

/** A group's heading: "force-free (errorEKF_CF, DEKF, …) · rank 4 of 4: ". */
function groupHead(g) {
  return h(
    'span',
    { class: 'observability-family', title: g.methods.join(', ') },
    `${g.labels.join(' and ')}${g.methods.length ? ` (${methodsText(g.methods)})` : ''}`,
    h('span', { class: 'observability-rank', text: ` · ${g.ranks.join(', ')}` }),
    ': ',
  );
}

/** The tooltip: each family's rank and condition, and the window. */
const details = (groups, window) => `${groups.flatMap((g) => g.labels.map((l, i) => `${l}: ${g.ranks[i]}, ${g.conditions[i]}`)).join('; ')}; ${window}`;

/**
 * A live note on a scenario's observability: `el` (role=status, polite)
 * and `el.dataset.state` (waiting, checking, done, blocked, failed; and
 * data-observed all or partly once done; data-seq the check shown) for
 * the eye and the tests.
 */
export class ObservabilityNote {
  /** `id`: the element's id; `label`: what the note is about, before the verdict (the Observers view's sensor set). */
  constructor({ id, label = '' } = {}) {
    this.label = label;
    this.seq = 0;
    this.el = h('div', { id, class: 'observability', role: 'status', 'aria-live': 'polite', 'data-state': 'waiting' });
  }

  /** Checks `scenario` after a short pause (a later call replaces it). */
  show(scenario) {
    clearTimeout(this.timer);
    const seq = ++this.seq;
    this.el.dataset.state = 'checking';
    this.timer = setTimeout(async () => {
      try {
        const obs = await observabilityOf(scenario);
        if (seq === this.seq) this.render(verdictSummary(obs));
      } catch (e) {
        if (seq === this.seq) this.failed(e);
      }
    }, DELAY_MS);
  }

  /** No verdict for now, and why (the scenario has problems, the drawing does not assemble). */
  blocked(why) {
    clearTimeout(this.timer);
    this.seq++;
    this.paint('blocked', h('span', { class: 'observability-line muted', text: `not checked: ${why}` }));
  }

  /** The core's error (a linkage that does not assemble, a bad sensor): its problems at their paths. */
  failed(e) {
    const problems = e?.problems?.length ? e.problems : [{ path: '', message: e?.message ?? String(e) }];
    this.paint(
      'failed',
      h(
        'ul',
        { class: 'observability-problems' },
        problems.map((p) => h('li', { class: 'field-error', text: p.path ? `${p.path}: ${p.message}` : p.message })),
      ),
    );
  }

  render(v) {
    const window = `over the first ${num(v.window)} s (${v.readings} readings)`;
    const lines = v.observed
      ? [h('span', { class: 'observability-line ok', title: details(v.groups, window), text: 'Every DOF observed.' })]
      : v.groups.map((g) =>
          h(
            'div',
            { class: `observability-group ${g.reasons.length ? 'short' : 'ok'}`, title: details([g], window) },
            groupHead(g),
            g.reasons.length
              ? h(
                  'ul',
                  { class: 'observability-reasons' },
                  g.reasons.map((r) => h('li', { text: r })),
                )
              : h('span', { text: 'every DOF observed.' }),
          ),
        );
    this.paint('done', lines);
    this.el.dataset.observed = v.observed ? 'all' : 'partly';
  }

  paint(s, ...body) {
    this.el.dataset.state = s;
    // Which check this is (a reader waits for a later one after an edit).
    this.el.dataset.seq = String(this.seq);
    delete this.el.dataset.observed;
    replace(
      this.el,
      h('span', { class: 'observability-title' }, this.label ? `${this.label} · observability` : 'Observability', ' ', glossaryButton('observability', '?')),
      ' ',
      body,
    );
    this.el.querySelector('.glossary-link').setAttribute('aria-label', 'Observability in the glossary');
  }
}

/**
 * The sensor field's note: the form's scenario checked after each check
 * of the form (state.problems), while it has no problems.
 */
export function wireSensorObservability(note) {
  const follow = () => {
    if (formIssues().length) return note.blocked('the scenario has problems (at their fields)');
    // The form's check is under way: the note follows its end (problems).
    if (document.body.dataset.form === 'checking') return;
    note.show(state.scenario);
  };
  subscribe(['problems', 'local'], follow);
  follow();
}

// The Observers view's notes, one per sensor set, kept across its redraws.
const studyNotes = new Map();

/** One note per `{label, scenario}` (the Observers view's scenarios), in a block for beside its table. */
export function studyVerdicts(items) {
  const notes = items.map(({ label, scenario }) => {
    const key = canonical(scenario);
    let note = studyNotes.get(key);
    if (!note) {
      note = new ObservabilityNote({ label });
      note.show(scenario);
      if (studyNotes.size >= CACHE_SIZE) studyNotes.delete(studyNotes.keys().next().value);
      studyNotes.set(key, note);
    }
    return note.el;
  });
  return h('div', { class: 'observability-list', 'data-testid': 'observability-list' }, notes);
}
