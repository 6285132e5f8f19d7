// Runs the Khronos glTF validator (npm `gltf-validator`, installed here by
// `npm ci`) on one .glb or .gltf file: prints the report's counts and every
// message, and exits 1 when it reports an error (2 on a usage or I/O error).
// Used by tests/export.rs.
import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';
import path from 'node:path';

const require = createRequire(import.meta.url);
const validator = require('gltf-validator');

const file = process.argv[2];
if (!file) {
  console.error('usage: node validate.mjs FILE.glb|FILE.gltf');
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
  maxIssues: 0,
  // External resources (none in twopass's exports) would be read beside it.
  externalResourceFunction: (uri) =>
    readFile(path.join(dir, decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
});
const i = report.issues;
console.log(`numErrors=${i.numErrors} numWarnings=${i.numWarnings} numInfos=${i.numInfos} numHints=${i.numHints}`);
for (const m of i.messages) {
  const sev = ['error', 'warning', 'info', 'hint'][m.severity] ?? m.severity;
  console.log(`${sev} ${m.code}: ${m.message}${m.pointer ? ` (${m.pointer})` : ''}`);
}
process.exit(i.numErrors > 0 ? 1 : 0);
