// The TextMate grammar on every shader of the repository: each file ends
// with no region left open (no comment or string swallowing the rest), the
// examples have no character the grammar calls illegal, and the examples'
// scopes are a snapshot (test/grammar/snapshots; UPDATE_SNAPSHOTS=1 rewrites
// them, to be reviewed like code).

import * as assert from "assert";
import * as fs from "fs";
import * as path from "path";
import * as oniguruma from "vscode-oniguruma";
import * as textmate from "vscode-textmate";

const ext = path.join(__dirname, "..", "..", "..");
const repo = path.join(ext, "..");

async function grammar(): Promise<textmate.IGrammar> {
  const wasm = fs.readFileSync(require.resolve("vscode-oniguruma/release/onig.wasm")).buffer;
  await oniguruma.loadWASM(wasm);
  const registry = new textmate.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (patterns: string[]) => new oniguruma.OnigScanner(patterns),
      createOnigString: (s: string) => new oniguruma.OnigString(s),
    }),
    loadGrammar: async (scope: string) => {
      if (scope !== "source.rtsl") return null;
      const file = path.join(ext, "syntaxes", "rtsl.tmLanguage.json");
      return textmate.parseRawGrammar(fs.readFileSync(file, "utf8"), file);
    },
  });
  const g = await registry.loadGrammar("source.rtsl");
  if (!g) throw new Error("no grammar");
  return g;
}

function shaders(dir: string, out: string[] = []): string[] {
  for (const e of fs.readdirSync(dir, { withFileTypes: true })) {
    const p = path.join(dir, e.name);
    if (e.isDirectory() && !["node_modules", "target", ".git"].includes(e.name)) shaders(p, out);
    else if (e.isFile() && e.name.endsWith(".rtsl")) out.push(p);
  }
  return out;
}

interface Token {
  line: number;
  col: number;
  text: string;
  scopes: string[];
}

function tokenize(g: textmate.IGrammar, text: string): { tokens: Token[]; closed: boolean } {
  let stack = textmate.INITIAL;
  const tokens: Token[] = [];
  text.split(/\r?\n/).forEach((line, i) => {
    const r = g.tokenizeLine(line, stack);
    for (const t of r.tokens) {
      tokens.push({ line: i + 1, col: t.startIndex + 1, text: line.slice(t.startIndex, t.endIndex), scopes: t.scopes });
    }
    stack = r.ruleStack;
  });
  // No region is open if a name after the end is a plain name at top level.
  const after = g.tokenizeLine("name", stack).tokens[0].scopes;
  return { tokens, closed: after.join(" ") === "source.rtsl variable.other.rtsl" };
}

describe("TextMate grammar", function () {
  this.timeout(20000);
  let g: textmate.IGrammar;
  before(async () => {
    g = await grammar();
  });

  const files = ["examples", "tests", "grammar/test", "preview/tests"].flatMap((d) => shaders(path.join(repo, d)));

  it("finds the repository's shaders", () => {
    assert.ok(files.length >= 30, `${files.length} shaders`);
  });

  it("leaves no region open at the end of any shader", () => {
    const open = files.filter((f) => !tokenize(g, fs.readFileSync(f, "utf8")).closed);
    assert.deepStrictEqual(open.map((f) => path.relative(repo, f)), []);
  });

  for (const f of shaders(path.join(repo, "examples"))) {
    const name = path.relative(path.join(repo, "examples"), f);
    it(`scopes ${name} as the snapshot says`, () => {
      const { tokens } = tokenize(g, fs.readFileSync(f, "utf8"));
      const illegal = tokens.filter((t) => t.scopes.some((s) => s.startsWith("invalid")));
      assert.deepStrictEqual(illegal, [], "characters the grammar does not know");
      const lines = tokens
        .filter((t) => t.text.trim() !== "")
        .map((t) => `${t.line}:${t.col} ${JSON.stringify(t.text)} ${t.scopes.slice(1).join(" ")}`);
      const text = lines.join("\n") + "\n";
      const snap = path.join(ext, "test", "grammar", "snapshots", name.replace(/[\\/]/g, "_") + ".scopes");
      if (process.env.UPDATE_SNAPSHOTS) {
        fs.mkdirSync(path.dirname(snap), { recursive: true });
        fs.writeFileSync(snap, text);
      }
      assert.ok(fs.existsSync(snap), `no snapshot ${snap}: run with UPDATE_SNAPSHOTS=1 and review it`);
      assert.strictEqual(text, fs.readFileSync(snap, "utf8"));
    });
  }

  it("colours frequencies, types, built-ins and predefined names", () => {
    const { tokens } = tokenize(g, "surface shader float4 s(primitive group float k) {\n  fragment float4 c = __position * N; // x\n  return normalize(c);\n}\n");
    const scope = (text: string) => tokens.find((t) => t.text === text)?.scopes.at(-1);
    assert.strictEqual(scope("surface"), "storage.type.shader-kind.rtsl");
    assert.strictEqual(scope("primitive group"), "storage.modifier.frequency.rtsl");
    assert.strictEqual(scope("fragment"), "storage.modifier.frequency.rtsl");
    assert.strictEqual(scope("float4"), "storage.type.builtin.rtsl");
    assert.strictEqual(scope("__position"), "variable.language.predefined.rtsl");
    assert.strictEqual(scope("N"), "variable.language.lighting.rtsl");
    assert.strictEqual(scope("normalize"), "support.function.builtin.rtsl");
    assert.strictEqual(scope("s"), "entity.name.function.rtsl");
    assert.strictEqual(scope(" x"), "comment.line.double-slash.rtsl");
  });
});
