// The preview pane's page (src/previewHtml.ts + media/preview.js) in
// headless Chromium with a stubbed VS Code API: a posted frame is shown
// (found pixel for pixel in a screenshot), its problems listed and its
// parameters turned into controls; the page says `ready`. Needs `chromium`
// (Debian package); CHROMIUM names another binary.

import * as assert from "assert";
import * as cp from "child_process";
import * as fs from "fs";
import * as os from "os";
import * as path from "path";
import * as zlib from "zlib";
import { previewHtml } from "../../src/previewHtml";

const ext = path.join(__dirname, "..", "..", "..");
const COLOUR = [220, 40, 90];

/** A solid `w` × `h` RGB PNG. */
function png(w: number, h: number, rgb: number[]): Buffer {
  const chunk = (type: string, data: Buffer) => {
    const len = Buffer.alloc(4);
    len.writeUInt32BE(data.length);
    const body = Buffer.concat([Buffer.from(type), data]);
    const crc = Buffer.alloc(4);
    crc.writeUInt32BE(zlib.crc32(body));
    return Buffer.concat([len, body, crc]);
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(w, 0);
  ihdr.writeUInt32BE(h, 4);
  ihdr.set([8, 2, 0, 0, 0], 8);
  const row = Buffer.concat([Buffer.from([0]), Buffer.from(Array(w).fill(rgb).flat())]);
  const raw = Buffer.concat(Array(h).fill(row));
  return Buffer.concat([
    Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]),
    chunk("IHDR", ihdr),
    chunk("IDAT", zlib.deflateSync(raw)),
    chunk("IEND", Buffer.alloc(0)),
  ]);
}

/** A non-interlaced 8-bit RGB or RGBA PNG's pixels as RGB. */
function decode(file: Buffer): { w: number; h: number; at: (x: number, y: number) => number[] } {
  let at = 8;
  let w = 0, h = 0, channels = 0;
  const idat: Buffer[] = [];
  while (at < file.length) {
    const len = file.readUInt32BE(at);
    const type = file.toString("ascii", at + 4, at + 8);
    const data = file.subarray(at + 8, at + 8 + len);
    if (type === "IHDR") {
      w = data.readUInt32BE(0);
      h = data.readUInt32BE(4);
      assert.strictEqual(data[8], 8, "8-bit");
      assert.strictEqual(data[12], 0, "not interlaced");
      channels = data[9] === 6 ? 4 : data[9] === 2 ? 3 : 0;
      assert.ok(channels > 0, `colour type ${data[9]}`);
    } else if (type === "IDAT") idat.push(data);
    at += 12 + len;
  }
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = w * channels;
  const out = Buffer.alloc(h * stride);
  for (let y = 0; y < h; y++) {
    const filter = raw[y * (stride + 1)];
    for (let x = 0; x < stride; x++) {
      const v = raw[y * (stride + 1) + 1 + x];
      const a = x >= channels ? out[y * stride + x - channels] : 0;
      const b = y > 0 ? out[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? out[(y - 1) * stride + x - channels] : 0;
      const p = a + b - c;
      const [pa, pb, pc] = [Math.abs(p - a), Math.abs(p - b), Math.abs(p - c)];
      const paeth = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      const pred = [0, a, b, (a + b) >> 1, paeth][filter];
      out[y * stride + x] = (v + pred) & 0xff;
    }
  }
  return { w, h, at: (x, y) => [...out.subarray((y * w + x) * channels, (y * w + x) * channels + 3)] };
}

describe("the preview pane's page in headless Chromium", function () {
  this.timeout(120000);
  const chromium = process.env.CHROMIUM ?? "chromium";
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "rtsl-webview-"));
  const parameters = [
    { object: "wall", name: "repeat", type: "float", frequency: "primitive group", value: [2], range: [0.5, 8] },
    { object: "wall", name: "tint", type: "clampf4", frequency: "primitive group", value: [0.75, 0.68, 0.6, 1], range: [0, 1] },
    { object: "wall", name: "offset", type: "float3", frequency: "primitive group", value: [0, 1, 2], range: [0, 4] },
  ];
  const frame = {
    type: "frame",
    png: png(64, 64, COLOUR).toString("base64"),
    width: 64,
    height: 64,
    time: 1.5,
    problems: ["stone.rtsl:3: [warning] a problem shown under the picture"],
    parameters,
  };
  const url = `file://${path.join(dir, "index.html")}`;
  const run = (args: string[]) =>
    cp.spawnSync(chromium, ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--window-size=800,600",
      "--virtual-time-budget=3000", ...args, url], { encoding: "utf8" });

  before(() => {
    fs.copyFileSync(path.join(ext, "media", "preview.js"), path.join(dir, "preview.js"));
    const stub = `<script nonce="n0nce">
      window.posted = [];
      window.acquireVsCodeApi = () => ({ postMessage: (m) => { window.posted.push(m); document.title = JSON.stringify(window.posted); } });
      window.addEventListener("load", () => window.postMessage(${JSON.stringify(frame)}, "*"));
    </script>`;
    const html = previewHtml({ script: "preview.js", cspSource: "file:", nonce: "n0nce" }).replace(
      '<script nonce="n0nce" src',
      `${stub}\n<script nonce="n0nce" src`,
    );
    fs.writeFileSync(path.join(dir, "index.html"), html);
  });

  after(() => fs.rmSync(dir, { recursive: true, force: true }));

  it("shows the frame", () => {
    const shot = path.join(dir, "shot.png");
    const r = run([`--screenshot=${shot}`]);
    assert.ok(fs.existsSync(shot), `no screenshot: ${r.stderr}`);
    const img = decode(fs.readFileSync(shot));
    // The 64 × 64 picture somewhere: a block of its colour that large.
    let found = false;
    for (let y = 0; y + 64 <= img.h && !found; y += 8) {
      for (let x = 0; x + 64 <= img.w && !found; x += 8) {
        const same = (dx: number, dy: number) => img.at(x + dx, y + dy).every((c, i) => c === COLOUR[i]);
        found = [0, 30, 56].every((d) => same(d, d) && same(56 - d, d));
      }
    }
    assert.ok(found, "the frame's picture is not in the screenshot");
  });

  it("lists the problems and makes a control of each parameter", () => {
    const r = run(["--dump-dom"]);
    const dom = r.stdout;
    assert.match(dom, /a problem shown under the picture/);
    assert.match(dom, /<input type="range"[^>]*data-name="repeat"/);
    assert.match(dom, /<input type="color"[^>]*data-name="tint"/);
    assert.match(dom, /data-name="offset\[2\]"/);
    assert.match(dom, /float · primitive group/);
    assert.match(dom, /1\.50 s/);
    assert.match(dom, /<title>[^<]*"type":"ready"/, "the page said ready");
  });
});
