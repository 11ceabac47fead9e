// `rtsl lsp` (RTSL_BIN, else the release build) with examples/flame.rtsl
// open: what the scripts measure and picture.
import { spawn } from "child_process";
import * as fs from "fs";
import * as path from "path";
import { createRequire } from "module";

const require = createRequire(import.meta.url);
const rpc = require("vscode-jsonrpc/node");
export const repo = path.join(path.dirname(new URL(import.meta.url).pathname), "..", "..");

export async function flameServer() {
  const bin = process.env.RTSL_BIN ?? path.join(process.env.CARGO_TARGET_DIR ?? path.join(repo, "target"), "release", "rtsl");
  const child = spawn(bin, ["lsp"], { stdio: ["pipe", "pipe", "ignore"] });
  const conn = rpc.createMessageConnection(new rpc.StreamMessageReader(child.stdout), new rpc.StreamMessageWriter(child.stdin));
  conn.listen();
  const flame = path.join(repo, "examples", "flame.rtsl");
  const uri = `file://${flame}`;
  const text = fs.readFileSync(flame, "utf8");
  const init = await conn.sendRequest("initialize", { processId: null, rootUri: `file://${repo}`, capabilities: {} });
  await conn.sendNotification("initialized", {});
  await conn.sendNotification("textDocument/didOpen", { textDocument: { uri, languageId: "rtsl", version: 1, text } });
  const stop = () => {
    conn.dispose();
    child.kill();
  };
  return { conn, init, uri, text, stop };
}
