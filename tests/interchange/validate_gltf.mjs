// Validate glTF files with the Khronos glTF Validator (npm package
// `gltf-validator`, which is a library without a command): prints each
// file's counts and issues, exits 1 if any file has an error or a warning.
//
//   npm install gltf-validator   (in this folder or any parent)
//   node tests/interchange/validate_gltf.mjs out/bunny.glb out/bunny.gltf
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";
import { basename } from "node:path";

const require = createRequire(process.cwd() + "/");
const validator = require("gltf-validator");
let failed = false;
for (const file of process.argv.slice(2)) {
  const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), {
    uri: basename(file),
    maxIssues: 100,
  });
  const i = report.issues;
  console.log(
    `${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints` +
      ` (validator ${report.validatorVersion})`,
  );
  for (const m of i.messages) {
    console.log(`  ${["error", "warning", "info", "hint"][m.severity]} ${m.code} ${m.pointer ?? ""}: ${m.message}`);
  }
  failed ||= i.numErrors > 0 || i.numWarnings > 0;
}
process.exit(failed ? 1 : 0);
