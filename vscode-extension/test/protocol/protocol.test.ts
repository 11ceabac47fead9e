// The server's requests the extension uses, against the real `rtsl`
// binary (RTSL_BIN, else $CARGO_TARGET_DIR/debug/rtsl, else
// ../target/debug/rtsl): `rtsl/cost` (with the profile's limits),
// `rtsl/compiled` for every target with its source map, `rtsl/frequencies`,
// and `rtsl/activeDocument`, which reaches a preview window's socket.

import * as assert from "assert";
import * as cp from "child_process";
import * as fs from "fs";
import * as net from "net";
import * as os from "os";
import * as path from "path";
import * as rpc from "vscode-jsonrpc/node";

const repo = path.join(__dirname, "..", "..", "..", "..");

function binary(): string {
  const target = process.env.CARGO_TARGET_DIR ?? path.join(repo, "target");
  const bin = process.env.RTSL_BIN ?? path.join(target, "debug", "rtsl");
  assert.ok(fs.existsSync(bin), `no rtsl binary at ${bin} (cargo build -p rtsl, or set RTSL_BIN)`);
  return bin;
}

describe("server requests the extension uses", function () {
  this.timeout(60000);
  const runtime = fs.mkdtempSync(path.join(os.tmpdir(), "rtsl-ext-"));
  const flame = path.join(repo, "examples", "flame.rtsl");
  const uri = `file://${flame}`;
  let child: cp.ChildProcess;
  let conn: rpc.MessageConnection;
  let window: net.Server;
  const followed: Promise<string> = new Promise((resolve) => {
    // A stand-in preview window on its private socket.
    const dir = path.join(runtime, "rtsl");
    fs.mkdirSync(dir, { mode: 0o700 });
    window = net.createServer((s) => {
      let buf = "";
      s.on("data", (d) => {
        buf += d.toString();
        for (const line of buf.split("\n").slice(0, -1)) {
          const m = JSON.parse(line);
          if (m.method === "rtsl/follow") resolve(m.params.path);
        }
        buf = buf.slice(buf.lastIndexOf("\n") + 1);
      });
    });
    window.listen(path.join(dir, "preview-1.sock"));
  });

  before(async () => {
    child = cp.spawn(binary(), ["lsp"], { env: { ...process.env, XDG_RUNTIME_DIR: runtime } });
    conn = rpc.createMessageConnection(
      new rpc.StreamMessageReader(child.stdout!),
      new rpc.StreamMessageWriter(child.stdin!),
    );
    conn.listen();
    await conn.sendRequest("initialize", {
      processId: process.pid,
      rootUri: `file://${repo}`,
      capabilities: {},
      initializationOptions: { rtsl: { profile: "nv30" } },
    });
    await conn.sendNotification("initialized", {});
    await conn.sendNotification("textDocument/didOpen", {
      textDocument: { uri, languageId: "rtsl", version: 1, text: fs.readFileSync(flame, "utf8") },
    });
  });

  after(() => {
    conn.dispose();
    child.kill();
    window.close();
    fs.rmSync(runtime, { recursive: true, force: true });
  });

  it("rtsl/cost: each shader's counts and the profile's limits", async () => {
    const r: any = await conn.sendRequest("rtsl/cost", { textDocument: { uri } });
    assert.strictEqual(r.profile, "nv30");
    assert.strictEqual(r.shaders[0].shader, "flame");
    const f = r.shaders[0].cost.fragment;
    for (const k of ["instructions", "temporaries", "interpolants", "textures"]) assert.strictEqual(typeof f[k], "number", k);
    assert.ok(r.limits.fragment.instructions > f.instructions, JSON.stringify(r.limits));
    assert.strictEqual(typeof r.limits.vertex.temporaries, "number");
  });

  for (const target of ["wgsl", "glsl", "arb", "nv30", "ir"]) {
    it(`rtsl/compiled ${target}: files whose source map points into the text and the source`, async () => {
      const r: any = await conn.sendRequest("rtsl/compiled", { textDocument: { uri }, target });
      const s = r.shaders[0];
      assert.strictEqual(s.target, target);
      assert.ok(s.files.length > 0, JSON.stringify(s).slice(0, 300));
      const sourceLines = fs.readFileSync(flame, "utf8").split("\n").length;
      for (const file of s.files) {
        const lines = file.text.split("\n").length;
        assert.ok(file.sourceMap.length > 0 || target === "ir", `${file.name} has no source map`);
        for (const e of file.sourceMap) {
          assert.ok(e.outputLine < lines, `${file.name}: line ${e.outputLine} of ${lines}`);
          if (e.uri === uri) assert.ok(e.line < sourceLines);
        }
      }
    });
  }

  it("rtsl/compiled answers an unknown target with an error", async () => {
    await assert.rejects(conn.sendRequest("rtsl/compiled", { textDocument: { uri }, target: "hlsl" }), /unknown target/);
  });

  it("rtsl/frequencies: every declaration with its frequency", async () => {
    const r: any = await conn.sendRequest("rtsl/frequencies", { textDocument: { uri } });
    const text = JSON.stringify(r);
    assert.match(text, /fragment/);
    assert.match(text, /vertex/);
  });

  const scene = path.join(repo, "examples", "scenes", "flame.toml");

  it("rtsl/frame: a PNG of the scene, its problems and its parameters", async () => {
    const r: any = await conn.sendRequest("rtsl/frame", { textDocument: { uri }, scene, time: 1.5, size: [64, 48] });
    const png = Buffer.from(r.png, "base64");
    assert.strictEqual(png.subarray(1, 4).toString(), "PNG");
    assert.deepStrictEqual([png.readUInt32BE(16), png.readUInt32BE(20)], [64, 48]);
    assert.deepStrictEqual(r.problems, []);
    const repeat = r.parameters.find((p: any) => p.object === "wall" && p.name === "repeat");
    assert.deepStrictEqual(repeat, {
      object: "wall", name: "repeat", type: "float", frequency: "primitive group", value: [2], range: [0.5, 8],
    });
  });

  it("rtsl/frame: a value set in the pane changes the picture", async () => {
    const ask = (params: unknown[]) =>
      conn.sendRequest("rtsl/frame", { textDocument: { uri }, scene, time: 1.5, size: [64, 48], params });
    const plain: any = await ask([]);
    const set: any = await ask([{ object: "wall", name: "repeat", value: [6] }]);
    assert.notStrictEqual(set.png, plain.png);
    assert.deepStrictEqual(set.parameters.find((p: any) => p.name === "repeat" && p.object === "wall").value, [6]);
  });

  it("rtsl/frame: unsaved broken text gives no picture and the problems", async () => {
    await conn.sendNotification("textDocument/didChange", {
      textDocument: { uri, version: 2 },
      contentChanges: [{ text: "surface shader float4 flame(" }],
    });
    const r: any = await conn.sendRequest("rtsl/frame", { textDocument: { uri }, scene, size: [32, 32] });
    assert.strictEqual(r.png, null);
    assert.ok(r.problems.some((p: string) => p.includes("flame.rtsl:")), JSON.stringify(r.problems));
    await conn.sendNotification("textDocument/didChange", {
      textDocument: { uri, version: 3 },
      contentChanges: [{ text: fs.readFileSync(flame, "utf8") }],
    });
  });

  it("rtsl/frame refuses a size it will not render", async () => {
    await assert.rejects(conn.sendRequest("rtsl/frame", { textDocument: { uri }, size: [0, 10] }), /size/);
  });

  it("rtsl/activeDocument reaches the preview windows as rtsl/follow", async () => {
    await conn.sendNotification("rtsl/activeDocument", { uri });
    assert.strictEqual(await followed, flame);
  });
});
