// What the page tells the user: the status line, notices at the top (info,
// warn, error) and the fatal error that stops the page.
import { h, $ } from './dom.js';
import { perf, setPageState } from './state.js';

export function setStatus(text) {
  $('#status').textContent = text;
}

export function notice(text, kind = 'info') {
  const close = h('button', { type: 'button', class: 'small ghost', 'aria-label': 'Dismiss', text: '×' });
  const n = h('div', { class: `notice ${kind}`, role: kind === 'error' ? 'alert' : 'status' }, h('span', { text }), close);
  close.addEventListener('click', () => n.remove());
  $('#notices').append(n);
}

export function fatal(text) {
  setPageState('fatal');
  perf.errors.push(text);
  setStatus('');
  notice(text, 'error');
}
