// The scenario as plain JSON (the format of `mbkf run FILE.json`), its
// differences from the default, and its encoding in the URL.

const UNSAFE_KEYS = new Set(['__proto__', 'constructor', 'prototype']);
/** Longest `#s=` value accepted (characters): far above any real scenario. */
export const MAX_URL_SCENARIO = 64 * 1024;

export const isObject = (v) => v != null && typeof v === 'object' && !Array.isArray(v);

export const clone = (v) => (v === undefined ? undefined : JSON.parse(JSON.stringify(v)));

/**
 * `s` running only `methods` (a share of a run split over workers): the
 * per-method values of `filter.plantNoise` and `filter.readingTime` keep
 * only those methods' keys, since a key for a method not in the scenario
 * is an error (docs/ALGORITHMS.md, "Values per method").
 */
export function withMethods(s, methods) {
  const out = { ...s, methods };
  for (const key of ['plantNoise', 'readingTime']) {
    const v = s.filter?.[key];
    if (isObject(v)) out.filter = { ...out.filter, [key]: Object.fromEntries(Object.entries(v).filter(([m]) => methods.includes(m))) };
  }
  return out;
}

/** The fields of `s` that differ from `base` (objects compared field by field, arrays whole). */
export function diff(s, base) {
  const out = {};
  for (const [k, v] of Object.entries(s)) {
    if (UNSAFE_KEYS.has(k) || v === undefined) continue;
    const b = base?.[k];
    if (isObject(v) && isObject(b)) {
      const d = diff(v, b);
      if (Object.keys(d).length) out[k] = d;
    } else if (JSON.stringify(v) !== JSON.stringify(b)) {
      out[k] = v;
    }
  }
  return out;
}

/** `patch` laid over `base` (objects merged field by field, everything else replaced). */
export function merge(base, patch) {
  const out = clone(base) ?? {};
  for (const [k, v] of Object.entries(patch)) {
    if (UNSAFE_KEYS.has(k)) continue;
    out[k] = isObject(v) && isObject(out[k]) ? merge(out[k], v) : clone(v);
  }
  return out;
}

/**
 * The default warm-up of a run of `duration` s: min(20 s, duration / 5),
 * the core's `default_warmup` (docs/API.md, `defaultWarmup`), which
 * tests/browser/lesson.test.mjs holds this copy to.
 */
export const defaultWarmup = (duration) => Math.min(20, duration / 5);

/**
 * The scenario `patch` stands for over `defaults` (a link's, a file's, an
 * example's): a patch without a warm-up takes the default warm-up of its
 * duration, as the core does with a scenario without one.
 */
export function scenarioOver(defaults, patch) {
  const out = merge(defaults, patch);
  if (!Object.hasOwn(patch, 'warmup') && Number.isFinite(out.duration)) out.warmup = defaultWarmup(out.duration);
  return out;
}

export function toBase64Url(text) {
  const bytes = new TextEncoder().encode(text);
  let bin = '';
  for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(bin).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}

/** Throws on anything that is not base64url of UTF-8. */
export function fromBase64Url(text) {
  if (!/^[A-Za-z0-9_-]*$/.test(text)) throw new Error('not base64url');
  const b64 = text.replace(/-/g, '+').replace(/_/g, '/') + '='.repeat((4 - (text.length % 4)) % 4);
  const bin = atob(b64);
  const bytes = Uint8Array.from(bin, (c) => c.charCodeAt(0));
  return new TextDecoder('utf-8', { fatal: true }).decode(bytes);
}

/**
 * The fields a link or file of `s` keeps over `defaults`: those that
 * differ, with the warm-up kept exactly when it is not the default
 * warm-up of `s`'s duration (which a reader gives back, scenarioOver).
 */
export function patchOf(s, defaults) {
  const d = diff(s, defaults);
  if (Number.isFinite(s.duration) && s.warmup !== undefined) {
    if (s.warmup === defaultWarmup(s.duration)) delete d.warmup;
    else d.warmup = s.warmup;
  }
  return d;
}

/** The compact `#s=` value of scenario `s` (only the fields that differ from `defaults`); '' for the default. */
export function encodeScenario(s, defaults) {
  const d = patchOf(s, defaults);
  return Object.keys(d).length ? toBase64Url(JSON.stringify(d)) : '';
}

/**
 * The readable `#s=` value of scenario `s`: the JSON of the fields that
 * differ from `defaults`, escaped only where a URL needs it (`%`, `&`, `#`,
 * `+`, blanks, `<`, `>`, backquote and control characters), so that it reads
 * as it was written; '' for the default.
 */
export function encodeScenarioJson(s, defaults) {
  const d = patchOf(s, defaults);
  return Object.keys(d).length ? escapeForHash(JSON.stringify(d)) : '';
}

// `[^ -~\u0080-\uffff]`: the control characters (outside printable ASCII and not above it).
const escapeForHash = (text) => text.replace(/[%&#+\s<>`]|[^ -~\u0080-\uffff]/g, (c) => encodeURIComponent(c));

/**
 * Whether a raw `#s=` value (as in the URL, still percent-encoded) is the
 * JSON form: it starts with `{` or with its escape `%7B`. The compact form is
 * base64url (A-Z, a-z, 0-9, `-`, `_`), which has neither, so the rule is
 * unambiguous.
 */
export const isJsonForm = (raw) => /^(\{|%7b)/i.test(raw);

/**
 * Decodes a raw `#s=` value (as in the URL) into a full scenario over
 * `defaults`: the JSON form (isJsonForm) or the compact base64url form.
 * Fields missing from it keep the default. Throws an Error with a
 * reader-friendly message when it is malformed.
 */
export function decodeScenario(value, defaults) {
  if (value.length > MAX_URL_SCENARIO) throw new Error(`the scenario in the link is too long (${value.length} characters)`);
  const patch = isJsonForm(value) ? parseJsonForm(value) : parseCompactForm(value);
  if (!isObject(patch)) throw new Error('the scenario in the link is not a JSON object');
  return scenarioOver(defaults, patch);
}

function parseCompactForm(value) {
  let text;
  try {
    text = fromBase64Url(lenientUnescape(value));
  } catch {
    throw new Error('the scenario in the link is not valid base64url');
  }
  return parseJson(text);
}

/**
 * The JSON form, percent-decoded (`+` is a plus sign, as browsers leave it;
 * when that does not parse, `+` is read again as a space, the form encoding
 * of URLSearchParams and Python's urlencode).
 */
function parseJsonForm(value) {
  const text = unescapeJson(value);
  try {
    return JSON.parse(text);
  } catch (e) {
    if (value.includes('+')) {
      try {
        return JSON.parse(unescapeJson(value.replace(/\+/g, ' ')));
      } catch {
        /* the first error is the one to report */
      }
    }
    throw new Error(`the scenario in the link is not valid JSON (${e.message})`);
  }
}

function unescapeJson(value) {
  try {
    return decodeURIComponent(value);
  } catch {
    throw new Error('the scenario in the link has a broken %-escape (a % must be followed by two hex digits: write % itself as %25)');
  }
}

function parseJson(text) {
  try {
    return JSON.parse(text);
  } catch (e) {
    throw new Error(`the scenario in the link is not valid JSON (${e.message})`);
  }
}

function lenientUnescape(value) {
  try {
    return decodeURIComponent(value);
  } catch {
    return value;
  }
}

/** The text of a `#s=` value as a person reads it: the JSON form percent-decoded, or null for the compact form. */
export function readableLink(value) {
  if (!isJsonForm(value)) return null;
  try {
    return decodeURIComponent(value);
  } catch {
    return value;
  }
}

/**
 * The raw value of `key` in `#a=1&b=2` (or `?a=1&b=2`) as it is in the URL,
 * still percent-encoded (the first one; null when absent). The `#s=` value
 * is read this way so that a `+` in its JSON stays a plus sign.
 */
export function rawParam(str, key) {
  for (const part of str.replace(/^[#?]/, '').split('&')) if (part.startsWith(`${key}=`)) return part.slice(key.length + 1);
  return null;
}

/** Reads `#a=1&b=2` (or `?a=1&b=2`) into a Map, tolerating junk. */
export function readParams(str) {
  try {
    return new URLSearchParams(str.replace(/^[#?]/, ''));
  } catch {
    return new URLSearchParams();
  }
}

/** Gets a value at a dotted path ("filter.mlWindow", "modelErrors.bars[0].massScale"). */
export function getPath(obj, path) {
  let v = obj;
  for (const key of splitPath(path)) {
    if (v == null) return undefined;
    v = v[key];
  }
  return v;
}

/** Sets a value at a dotted path, creating objects on the way. */
export function setPath(obj, path, value) {
  const keys = splitPath(path);
  let v = obj;
  for (const key of keys.slice(0, -1)) {
    if (UNSAFE_KEYS.has(key)) return;
    if (v[key] == null || typeof v[key] !== 'object') v[key] = {};
    v = v[key];
  }
  const last = keys.at(-1);
  if (UNSAFE_KEYS.has(last)) return;
  if (value === undefined) delete v[last];
  else v[last] = value;
}

export const splitPath = (path) => path.split(/\.|\[(\d+)\]/).filter((k) => k !== undefined && k !== '');

/** JSON with object keys sorted: equal scenarios give equal text whatever the editing order. */
export function canonical(v) {
  return JSON.stringify(v, (_k, x) =>
    isObject(x)
      ? Object.fromEntries(
          Object.keys(x)
            .sort()
            .map((key) => [key, x[key]]),
        )
      : x,
  );
}
