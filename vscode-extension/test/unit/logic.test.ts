// The extension's pure logic: which server runs, the settings the server
// gets, the status bar's text, the source map and compiled-document URIs.

import * as assert from "assert";
import { chooseServer } from "../../src/serverPath";
import { serverSettings } from "../../src/settings";
import { statusText } from "../../src/status";
import { generatedLines, sourceLines, runs, MapEntry } from "../../src/sourceMap";
import { encode, decode } from "../../src/compiledUri";

describe("server path", () => {
  const bundled = "/ext/server/rtsl";
  it("uses the setting only in a trusted workspace", () => {
    const exists = () => true;
    assert.deepStrictEqual(chooseServer({ setting: "/opt/rtsl", trusted: true, bundled, exists }), {
      command: "/opt/rtsl",
      source: "setting",
    });
    assert.strictEqual(chooseServer({ setting: "/opt/rtsl", trusted: false, bundled, exists }).source, "bundled");
  });
  it("falls back to the bundled binary, then PATH", () => {
    assert.strictEqual(chooseServer({ setting: "  ", trusted: true, bundled, exists: () => true }).command, bundled);
    assert.deepStrictEqual(chooseServer({ setting: undefined, trusted: true, bundled, exists: () => false }), {
      command: "rtsl",
      source: "PATH",
    });
  });
});

describe("settings", () => {
  const from = (o: Record<string, unknown>) => serverSettings((k) => o[k]);
  it("maps what is set, with the server's names", () => {
    assert.deepStrictEqual(
      from({ profile: "arb", include: ["inc"], lightFiles: ["l.rtsl"], lights: ["simple_light:ac=1"], deformation: "wave" }),
      { profile: "arb", include: ["inc"], lightFiles: ["l.rtsl"], lights: ["simple_light:ac=1"], deformation: "wave" },
    );
  });
  it("leaves out empty lists, so that rtsl.toml's stay", () => {
    assert.deepStrictEqual(from({ profile: "nv30", lights: [], include: ["", "  "], deformation: "" }), {
      profile: "nv30",
    });
  });
  it("drops values of the wrong kind", () => {
    assert.deepStrictEqual(from({ profile: "gf3", lights: "simple_light", include: [3, "a"] }), { include: ["a"] });
  });
});

describe("status text", () => {
  const cost = (fi: number) => ({
    shader: "flame",
    cost: {
      vertex: { instructions: 6, temporaries: 0, interpolants: 2, textures: 0 },
      fragment: { instructions: fi, temporaries: 6, interpolants: 2, textures: 3 },
    },
  });
  const limits = {
    vertex: { instructions: 256, temporaries: 16 },
    fragment: { instructions: 1024, temporaries: 32, interpolants: 8, textures: 16 },
  };
  it("shows the counts against the limits", () => {
    const s = statusText(cost(140), "nv30", limits);
    assert.strictEqual(s.text, "flame · nv30 · V 6/256 · F 140/1024");
    assert.strictEqual(s.over, false);
    assert.match(s.tooltip, /fragment: 140\/1024 instructions, 6\/32 temporaries, 2\/8 interpolants, 3\/16 textures/);
  });
  it("warns over a limit", () => {
    const s = statusText(cost(2000), "nv30", limits);
    assert.ok(s.over);
    assert.ok(s.text.startsWith("$(warning) "));
  });
  it("shows bare counts without limits", () => {
    assert.strictEqual(statusText(cost(140), "modern").text, "flame · modern · V 6 · F 140");
  });
});

describe("source map", () => {
  const a = "file:///w/flame.rtsl";
  const lib = "file:///w/lib.rtsl";
  const map: MapEntry[] = [
    { outputLine: 3, uri: a, line: 10 },
    { outputLine: 4, uri: a, line: 10 },
    { outputLine: 5, uri: a, line: 11 },
    { outputLine: 9, uri: lib, line: 2 },
    { outputLine: 12, uri: a, line: 20 },
  ];
  it("finds the generated lines of a selection", () => {
    assert.deepStrictEqual(generatedLines(map, a, 10, 11), [3, 4, 5]);
    assert.deepStrictEqual(generatedLines(map, a, 2, 2), []);
    assert.deepStrictEqual(generatedLines(map, lib, 0, 5), [9]);
  });
  it("and back, per file", () => {
    const back = sourceLines(map, 4, 9);
    assert.deepStrictEqual(back.get(a), [10, 11]);
    assert.deepStrictEqual(back.get(lib), [2]);
  });
  it("joins consecutive lines", () => {
    assert.deepStrictEqual(runs([3, 4, 5, 9, 12, 13]), [[3, 5], [9, 9], [12, 13]]);
  });
});

describe("compiled documents", () => {
  it("round-trip their address", () => {
    const c = { source: "file:///w/a b.rtsl", target: "nv30", shader: "flame", file: "flame.fp1" };
    const { path, query } = encode(c);
    assert.strictEqual(path, "/flame.fp1");
    assert.deepStrictEqual(decode(query), c);
    assert.strictEqual(decode("target=wgsl"), undefined);
  });
});
