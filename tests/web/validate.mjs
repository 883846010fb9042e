// Runs the Khronos glTF-Validator on each file given; prints one JSON report per
// line: {"file", "errors", "warnings", "infos", "messages": [first 20 issues]}.
import { readFileSync } from "node:fs";
import { validateBytes } from "gltf-validator";

for (const file of process.argv.slice(2)) {
  const report = await validateBytes(new Uint8Array(readFileSync(file)), { maxIssues: 200 });
  const i = report.issues;
  console.log(JSON.stringify({
    file,
    errors: i.numErrors, warnings: i.numWarnings, infos: i.numInfos, hints: i.numHints,
    messages: i.messages.filter((m) => m.severity <= 1).slice(0, 20).map((m) => `${m.severity === 0 ? "error" : "warning"} ${m.code} ${m.pointer ?? ""}: ${m.message}`),
    animations: report.info?.animationCount, nodes: report.info?.nodeCount,
  }));
}
