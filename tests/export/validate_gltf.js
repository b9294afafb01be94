// Run the Khronos glTF Validator on each file given (and the buffers it
// names beside it); exit 1 if any has errors or warnings.  Usage: node validate_gltf.js NODE_MODULES_DIR FILE...
const path = require('path');
const fs = require('fs');
const validator = require(path.resolve(process.argv[2], 'gltf-validator'));
(async () => {
  let bad = 0;
  for (const file of process.argv.slice(3)) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
      uri: file, maxIssues: 100,
      // A shared rig is a file beside (or above) the .gltf that names it.
      externalResourceFunction: (uri) => new Promise((ok, bad) => fs.readFile(
        path.resolve(path.dirname(file), decodeURIComponent(uri)), (e, d) => e ? bad(e) : ok(new Uint8Array(d)))),
    });
    const i = report.issues;
    console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos` +
                ` (validator ${report.validatorVersion})`);
    for (const m of i.messages) if (m.severity <= 1) console.log(`  [${m.severity ? 'warning' : 'error'}] ${m.code} ${m.pointer || ''}: ${m.message}`);
    if (i.numErrors > 0 || i.numWarnings > 0) bad = 1;
  }
  process.exit(bad);
})().catch((e) => { console.error(e); process.exit(1); });
