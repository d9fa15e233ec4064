// Validates one glTF 2.0 file (.glb or .gltf) with the Khronos glTF validator and prints a
// one-line JSON summary: {"errors":N,"warnings":N,"infos":N,"hints":N,"messages":[...]}.
// Exit status: 0 when the file has no errors, 1 when it has, 2 when it could not be read.
// Usage: node validate.mjs FILE
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import validator from 'gltf-validator';

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate.mjs FILE.glb');
  process.exit(2);
}
let bytes;
try {
  bytes = new Uint8Array(await readFile(file));
} catch (e) {
  console.error(`${file}: ${e.message}`);
  process.exit(2);
}
const dir = path.dirname(file);
const report = await validator.validateBytes(bytes, {
  uri: path.basename(file),
  maxIssues: 100,
  externalResourceFunction: (uri) =>
    readFile(path.resolve(dir, decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
});
const issues = report.issues;
console.log(JSON.stringify({
  errors: issues.numErrors,
  warnings: issues.numWarnings,
  infos: issues.numInfos,
  hints: issues.numHints,
  messages: issues.messages.map((m) => `${m.severity} ${m.code} ${m.pointer ?? ''}: ${m.message}`),
}));
process.exit(issues.numErrors === 0 ? 0 : 1);
