// Serves tests/web and one GLB for the headless-Chromium check; writes the
// page's POST /report to the file given and exits. Usage: node serve.mjs GLB OUT.json PORTFILE
import { createServer } from "node:http";
import { readFileSync, writeFileSync } from "node:fs";
import { extname, join, normalize } from "node:path";
const [glb, out, portFile] = process.argv.slice(2);
const root = new URL(".", import.meta.url).pathname;
const types = { ".html": "text/html", ".js": "text/javascript", ".mjs": "text/javascript", ".glb": "model/gltf-binary", ".gltf": "model/gltf+json" };
const server = createServer((req, res) => {
  const url = new URL(req.url, "http://x");
  if (req.method === "POST" && url.pathname === "/report") {
    let body = "";
    req.on("data", (c) => (body += c));
    req.on("end", () => { writeFileSync(out, body); res.end("ok"); setTimeout(() => process.exit(0), 50); });
    return;
  }
  try {
    const file = url.pathname === "/model" ? glb : join(root, normalize(url.pathname));
    const bytes = readFileSync(file);
    res.writeHead(200, { "content-type": types[extname(file)] ?? "application/octet-stream" });
    res.end(bytes);
  } catch { res.writeHead(404); res.end(); }
});
server.listen(0, "127.0.0.1", () => writeFileSync(portFile, String(server.address().port)));
setTimeout(() => process.exit(3), 60000);
