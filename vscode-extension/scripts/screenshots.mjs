// Pictures for the README, made from the real server and Chromium:
// media/frequency-colours.png (the flame's source coloured by the server's
// frequency modifiers with the extension's default colours) and
// media/preview-pane.png (the preview pane's page with an `rtsl/frame`).
// Run: RTSL_BIN=... node scripts/screenshots.mjs (needs `chromium`).
import { spawnSync } from "child_process";
import * as fs from "fs";
import * as os from "os";
import * as path from "path";
import { createRequire } from "module";

const require = createRequire(import.meta.url);
import { flameServer, repo } from "./flame-server.mjs";

const ext = path.join(repo, "vscode-extension");
const pkg = JSON.parse(fs.readFileSync(path.join(ext, "package.json"), "utf8"));
const rules = pkg.contributes.configurationDefaults["editor.semanticTokenColorCustomizations"].rules;

const { conn, init, uri, text, stop } = await flameServer();
const legend = init.capabilities.semanticTokensProvider.legend;
const tokens = (await conn.sendRequest("textDocument/semanticTokens/full", { textDocument: { uri } })).data;
const scene = path.join(repo, "examples", "scenes", "flame.toml");
const frame = await conn.sendRequest("rtsl/frame", { textDocument: { uri }, scene, time: 1.5, size: [256, 256] });
stop();

// Lines 61-95 of the flame: the start of its shader, where constants,
// per-group values (the time) and per-fragment ones meet.
const lines = text.split("\n");
const [first, last] = [60, 94];
const spans = new Map();
let line = 0, col = 0;
for (let i = 0; i < tokens.length; i += 5) {
  line += tokens[i];
  col = tokens[i] === 0 ? col + tokens[i + 1] : tokens[i + 1];
  const mods = legend.tokenModifiers.filter((_, b) => tokens[i + 4] & (1 << b));
  const style = [];
  for (const m of ["constant", "primitiveGroup", "vertex", "fragment", "perlight"]) {
    const r = rules[`*.${m}:rtsl`];
    if (!mods.includes(m) || !r) continue;
    if (r.foreground) style.push(`color:${r.foreground}`);
    if (r.fontStyle === "underline") style.push("text-decoration:underline");
  }
  if (!spans.has(line)) spans.set(line, []);
  spans.get(line).push({ col, len: tokens[i + 2], style: style.join(";") });
}
const esc = (s) => s.replace(/[&<>]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;" })[c]);
let body = "";
for (let l = first; l <= last; l++) {
  let out = "", at = 0;
  for (const s of (spans.get(l) ?? []).sort((a, b) => a.col - b.col)) {
    out += esc(lines[l].slice(at, s.col)) + `<span style="${s.style}">${esc(lines[l].slice(s.col, s.col + s.len))}</span>`;
    at = s.col + s.len;
  }
  body += `<span class="n">${String(l + 1).padStart(3)}</span> ${out + esc(lines[l].slice(at))}\n`;
}
const key = ["constant", "primitiveGroup", "vertex", "fragment", "perlight"]
  .map((m) => `<span style="color:${rules[`*.${m}:rtsl`].foreground ?? "#ccc"};${rules[`*.${m}:rtsl`].fontStyle ? "text-decoration:underline" : ""}">${m}</span>`)
  .join(" · ");
const dir = fs.mkdtempSync(path.join(os.tmpdir(), "rtsl-shots-"));
const page = `<!DOCTYPE html><html><body style="background:#1e1e1e;color:#d4d4d4;margin:12px;font:13px DejaVu Sans Mono,monospace">
<div style="font-family:DejaVu Sans,sans-serif;margin-bottom:8px">${key}</div><pre style="margin:0">${body}</pre></body></html>`;
fs.writeFileSync(path.join(dir, "colours.html"), page);
const shot = (html, out, size) => {
  const r = spawnSync(process.env.CHROMIUM ?? "chromium", ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
    `--window-size=${size}`, "--virtual-time-budget=3000", `--screenshot=${out}`, `file://${html}`], { encoding: "utf8" });
  if (!fs.existsSync(out)) throw new Error(r.stderr);
  console.log(`${path.relative(ext, out)}`);
};
shot(path.join(dir, "colours.html"), path.join(ext, "media", "frequency-colours.png"), "760,560");

// The pane's page with the frame, a stub standing in for VS Code.
const { previewHtml } = require(path.join(ext, "out", "src", "previewHtml.js"));
fs.copyFileSync(path.join(ext, "media", "preview.js"), path.join(dir, "preview.js"));
const stub = `<script nonce="n">window.acquireVsCodeApi = () => ({ postMessage() {} });
window.addEventListener("load", () => window.postMessage(${JSON.stringify({ type: "frame", ...frame })}, "*"));</script>`;
const pane = previewHtml({ script: "preview.js", cspSource: "file:", nonce: "n" }).replace('<script nonce="n" src', `${stub}\n<script nonce="n" src`);
fs.writeFileSync(path.join(dir, "pane.html"), pane);
shot(path.join(dir, "pane.html"), path.join(ext, "media", "preview-pane.png"), "560,560");
fs.rmSync(dir, { recursive: true, force: true });
