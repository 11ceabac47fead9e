// The light binding picker's scan and the cost report's page.

import * as assert from "assert";
import { lightShaders, lightSettings } from "../../src/lights";
import { costReportHtml, CostReport } from "../../src/costReport";

describe("light shaders of a file", () => {
  it("are the light shader definitions, not comments or surfaces", () => {
    const text = [
      "// light shader float4 commented (float4 a) {}",
      "light shader float4",
      "simple_light (primitive group float4 ac) { return ac; }",
      "/* light shader float4 hidden() { } */",
      "surface shader float4 s() { return {1,1,1,1}; }",
      "light   shader float4 spot(float k) { return {k,k,k,1}; }",
    ].join("\n");
    assert.deepStrictEqual(lightShaders(text), ["simple_light", "spot"]);
  });
  it("give the settings: names, and each file once", () => {
    assert.deepStrictEqual(
      lightSettings([
        { name: "a", file: "/w/l.rtsl" },
        { name: "b", file: "/w/l.rtsl" },
      ]),
      { lights: ["a", "b"], lightFiles: ["/w/l.rtsl"] },
    );
  });
});

describe("cost report", () => {
  const stage = (instructions: number) => ({ instructions, alu: instructions - 2, tex: 2, temporaries: 3, interpolants: 2, textures: 1 });
  const report: CostReport = {
    profile: "nv30",
    limits: { vertex: { instructions: 256 }, fragment: { instructions: 100, temporaries: 32 } },
    shaders: [
      {
        shader: "flame",
        cost: {
          vertex: stage(6),
          fragment: stage(140),
          host_operations: 8,
          lines: [
            { file: "/w/flame.rtsl", line: 30, vertex: 0, fragment: 21 },
            { file: "/w/flame.rtsl", line: 62, vertex: 4, fragment: 0 },
          ],
        },
      },
    ],
  };
  const html = costReportHtml(report, "n");
  it("shows each stage against its limits, over ones marked", () => {
    assert.match(html, /<td>vertex<\/td><td class="">6\/256<\/td>/);
    assert.match(html, /<td class="over">140\/100<\/td>/);
    assert.match(html, /host: 8 operations per draw/);
  });
  it("draws a bar per line and stage, scaled to the costliest", () => {
    assert.match(html, /data-line="30"><td>flame.rtsl:30<\/td><td><span class="bar vertex" style="width:0px"><\/span> 0<\/td><td><span class="bar fragment" style="width:100px"><\/span> 21/);
    assert.match(html, /class="bar vertex" style="width:19px"><\/span> 4/);
  });
  it("escapes names", () => {
    const odd = costReportHtml({ ...report, shaders: [{ ...report.shaders[0], shader: "<b>" }] }, "n");
    assert.ok(odd.includes("&lt;b&gt;") && !odd.includes("<h2><b>"));
  });
});
