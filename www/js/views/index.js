// The views in their tabs' order (the contract of a view in common.js).
import { mechanismView } from './mechanism.js';
import { historiesView } from './histories.js';
import { accuracyView } from './accuracy.js';
import { innovationView } from './innovation.js';
import { adaptationView } from './adaptation.js';
import { sweepView } from './sweep.js';
import { costView } from './cost.js';
import { paperView } from './paper.js';
import { observersView } from './observers.js';

export const VIEWS = [mechanismView, historiesView, accuracyView, innovationView, adaptationView, sweepView, costView, paperView, observersView];
export const DEFAULT_VIEW = 'mechanism';

/** Whether `id` names a view. */
export const isView = (id) => VIEWS.some((v) => v.id === id);

/** The title of view `id` (empty when there is none). */
export const viewTitle = (id) => VIEWS.find((v) => v.id === id)?.title ?? '';
