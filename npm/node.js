// The Node entry of mbkf (package.json "exports" condition "node"):
// the same API as the browser build (./mbkf.js), initialised on import
// from the bundled .wasm, so that no `await init()` is needed. Calling
// `init()` or `initSync()` anyway does nothing more (browser code runs
// unchanged).
import { readFileSync } from "node:fs";
import { initSync } from "./mbkf.js";

const output = initSync({ module: readFileSync(new URL("./mbkf_bg.wasm", import.meta.url)) });

export * from "./mbkf.js";

/** Already initialised under Node: resolves to the module's exports at once. */
export default async function init() {
  return output;
}
