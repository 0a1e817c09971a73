// Validates one .glb/.gltf with the Khronos glTF validator and prints one JSON line:
// {"numErrors": N, "numWarnings": N, "messages": [...errors and warnings...]}.
// Usage: node tests/tools/validate.js FILE. Exit 0 when the report was made (whatever it says).
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

const file = process.argv[2];
const data = new Uint8Array(fs.readFileSync(file));
validator
  .validateBytes(data, {
    uri: path.basename(file),
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, bytes) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(bytes)));
      }),
  })
  .then((report) => {
    const messages = (report.issues.messages || [])
      .filter((m) => m.severity <= 1)
      .map((m) => `${m.code} ${m.pointer || ''}: ${m.message}`);
    console.log(JSON.stringify({
      numErrors: report.issues.numErrors,
      numWarnings: report.issues.numWarnings,
      messages: messages,
    }));
  })
  .catch((error) => {
    console.log(JSON.stringify({numErrors: -1, numWarnings: -1, messages: [String(error)]}));
  });
