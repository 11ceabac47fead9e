// The platform VSIX: `vsce package --target linux-x64` (offline: the
// extension is bundled, no dependency is fetched), then its entries read
// from the zip's central directory.

import * as assert from "assert";
import * as cp from "child_process";
import * as fs from "fs";
import * as path from "path";
import * as zlib from "zlib";

const ext = path.join(__dirname, "..", "..", "..");

interface Entry {
  name: string;
  /** Unix mode bits, where the zip records them. */
  mode: number;
  size: number;
  /** Compression method, compressed size and where the local header is. */
  method: number;
  compressed: number;
  offset: number;
}

/** The entries of a zip file (its central directory). */
function entries(zip: Buffer): Entry[] {
  const eocd = zip.lastIndexOf(Buffer.from([0x50, 0x4b, 0x05, 0x06]));
  assert.ok(eocd >= 0, "not a zip file");
  const count = zip.readUInt16LE(eocd + 10);
  let at = zip.readUInt32LE(eocd + 16);
  const out: Entry[] = [];
  for (let i = 0; i < count; i++) {
    assert.strictEqual(zip.readUInt32LE(at), 0x02014b50, "central directory entry");
    const size = zip.readUInt32LE(at + 24);
    const nameLen = zip.readUInt16LE(at + 28);
    const extraLen = zip.readUInt16LE(at + 30);
    const commentLen = zip.readUInt16LE(at + 32);
    const mode = zip.readUInt32LE(at + 38) >>> 16;
    const method = zip.readUInt16LE(at + 10);
    const compressed = zip.readUInt32LE(at + 20);
    const offset = zip.readUInt32LE(at + 42);
    out.push({ name: zip.toString("utf8", at + 46, at + 46 + nameLen), mode, size, method, compressed, offset });
    at += 46 + nameLen + extraLen + commentLen;
  }
  return out;
}

/** An entry's bytes (stored or deflated). */
function read(zip: Buffer, e: Entry): Buffer {
  const start = e.offset + 30 + zip.readUInt16LE(e.offset + 26) + zip.readUInt16LE(e.offset + 28);
  const data = zip.subarray(start, start + e.compressed);
  return e.method === 8 ? zlib.inflateRawSync(data) : data;
}

describe("the VSIX", function () {
  this.timeout(180000);
  let list: Entry[];
  before(() => {
    const run = cp.spawnSync("npm", ["run", "package"], { cwd: ext, encoding: "utf8" });
    assert.strictEqual(run.status, 0, run.stdout + run.stderr);
    list = entries(fs.readFileSync(path.join(ext, "rtsl-linux-x64.vsix")));
  });

  it("carries the server binary, executable", () => {
    const bin = list.find((e) => e.name === "extension/server/rtsl");
    assert.ok(bin, list.map((e) => e.name).join("\n"));
    assert.ok(bin.size > 1 << 20, `${bin.size} bytes`);
    assert.ok((bin.mode & 0o111) !== 0, `mode ${bin.mode.toString(8)}`);
  });

  it("carries the bundle, the grammar and the language configuration", () => {
    for (const name of [
      "extension/dist/extension.js",
      "extension/syntaxes/rtsl.tmLanguage.json",
      "extension/language-configuration.json",
      "extension/media/preview.js",
      "extension/package.json",
      "extension/readme.md",
      "extension/changelog.md",
    ]) {
      assert.ok(list.some((e) => e.name === name), `${name} missing`);
    }
  });

  it("carries no sources, tests or node_modules", () => {
    const stray = list.filter((e) => /node_modules|\/src\/|\/test\/|\.ts$|\.map$|tsconfig/.test(e.name));
    assert.deepStrictEqual(stray.map((e) => e.name), []);
  });

  it("is built for linux-x64", () => {
    const manifest = list.find((e) => e.name === "extension.vsixmanifest");
    assert.ok(manifest);
    const text = read(fs.readFileSync(path.join(ext, "rtsl-linux-x64.vsix")), manifest).toString("utf8");
    assert.match(text, /TargetPlatform="linux-x64"/);
  });
});
