#!/usr/bin/env node
// tests/cli/validate_gltf.js — runs the Khronos glTF Validator (npm package
// gltf-validator, installed by scripts/setup.sh into tests/cli/node_modules_root) on one
// .gltf or .glb. External resources (.bin, images) are read from beside the file.
// Prints the issue summary and every error; exits 1 on any error, 2 on usage problems.
'use strict';
const fs = require('fs');
const path = require('path');

let validator;
try {
  validator = require(path.join(__dirname, 'node_modules_root', 'node_modules', 'gltf-validator'));
} catch (e) {
  console.error('validate_gltf: gltf-validator is not installed (run scripts/setup.sh)');
  process.exit(2);
}

const file = process.argv[2];
if (!file) {
  console.error('usage: validate_gltf.js FILE.gltf|FILE.glb');
  process.exit(2);
}
const dir = path.dirname(file);
const bytes = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(bytes, {
  uri: path.basename(file),
  maxIssues: 0,
  externalResourceFunction: (uri) => new Promise((resolve, reject) => {
    const target = path.join(dir, decodeURIComponent(uri));
    fs.readFile(target, (err, data) => err ? reject(err.toString()) : resolve(new Uint8Array(data)));
  }),
}).then((report) => {
  const s = report.issues;
  console.log(`${file}: ${s.numErrors} errors, ${s.numWarnings} warnings, ` +
              `${s.numInfos} infos, ${s.numHints} hints (validator ${report.validatorVersion})`);
  for (const m of s.messages) {
    if (m.severity <= 1) console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code}: ${m.message} (${m.pointer || ''})`);
  }
  process.exit(s.numErrors > 0 ? 1 : 0);
}, (err) => {
  console.error(`${file}: validation failed: ${err}`);
  process.exit(1);
});
