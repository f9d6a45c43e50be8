// Validates .glb/.gltf files with the Khronos glTF validator; prints one JSON line per file
// ({"file", "errors", "warnings", "messages"}) and exits 1 if any file has an error.
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

async function validate(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 50,
    externalResourceFunction: (uri) =>
      Promise.resolve(new Uint8Array(fs.readFileSync(path.join(path.dirname(file), decodeURIComponent(uri))))),
  });
  const messages = report.issues.messages.filter((m) => m.severity <= 1)
      .map((m) => `${m.severity === 0 ? 'error' : 'warning'} ${m.code}: ${m.message} (${m.pointer || ''})`);
  return { file, errors: report.issues.numErrors, warnings: report.issues.numWarnings, messages };
}

(async () => {
  let failed = false;
  for (const file of process.argv.slice(2)) {
    try {
      const r = await validate(file);
      console.log(JSON.stringify(r));
      if (r.errors > 0) failed = true;
    } catch (e) {
      console.log(JSON.stringify({ file, errors: 1, warnings: 0, messages: [String(e)] }));
      failed = true;
    }
  }
  process.exit(failed ? 1 : 0);
})();
