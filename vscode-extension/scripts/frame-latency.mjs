// The preview pane's path, timed: `rtsl/frame` answered by `rtsl lsp` for
// the flame (default scene and flame.toml, 384 × 384 as the pane asks),
// after an unsaved edit each time (a new program: load, pipeline, frame,
// PNG). JSON on stdout. Run: RTSL_BIN=target/release/rtsl node scripts/frame-latency.mjs [N]
import * as path from "path";
import { flameServer, repo } from "./flame-server.mjs";

const n = Number(process.argv[2] ?? 20);
const { conn, uri, text, stop } = await flameServer();

const summary = (ms) => {
  ms.sort((a, b) => a - b);
  const at = (q) => ms[Math.round((ms.length - 1) * q)];
  return { n: ms.length, p50_ms: at(0.5), p99_ms: at(0.99), max_ms: at(1) };
};
let version = 1;
async function run(scene) {
  const out = [];
  for (let i = 0; i < n; i++) {
    version += 1;
    const edited = text.replace("float FlameTemperature = 0.6;", `float FlameTemperature = 0.${500 + version};`);
    await conn.sendNotification("textDocument/didChange", { textDocument: { uri, version }, contentChanges: [{ text: edited }] });
    const t = performance.now();
    const r = await conn.sendRequest("rtsl/frame", { textDocument: { uri }, scene, time: 1.5, size: [384, 384] });
    if (!r.png) throw new Error(JSON.stringify(r.problems));
    out.push(performance.now() - t);
  }
  return summary(out);
}
const first = performance.now();
await conn.sendRequest("rtsl/frame", { textDocument: { uri }, size: [384, 384] });
const firstMs = performance.now() - first;
const result = {
  first_frame_ms: firstMs,
  edit_then_frame_default_scene: await run(undefined),
  edit_then_frame_flame_scene: await run(path.join(repo, "examples", "scenes", "flame.toml")),
};
console.log(JSON.stringify(result, null, 2));
stop();
