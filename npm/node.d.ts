// Types of the Node entry: the same API as ./mbkf.js, already initialised.
export * from "./mbkf.js";
export { default } from "./mbkf.js";
