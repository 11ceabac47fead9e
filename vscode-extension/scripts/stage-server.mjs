// Copies the `rtsl` binary the VSIX carries into server/: RTSL_BIN, else
// the release build ($CARGO_TARGET_DIR or ../target); its debug information
// is stripped (the release profile keeps some for profiling).
import { spawnSync } from "child_process";
import * as fs from "fs";
import * as path from "path";

const here = path.dirname(new URL(import.meta.url).pathname);
const target = process.env.CARGO_TARGET_DIR ?? path.join(here, "..", "..", "target");
const bin = process.env.RTSL_BIN ?? path.join(target, "release", "rtsl");
if (!fs.existsSync(bin)) {
  console.error(`no rtsl binary at ${bin}: run \`cargo build --release -p rtsl\` or set RTSL_BIN`);
  process.exit(1);
}
const out = path.join(here, "..", "server");
fs.mkdirSync(out, { recursive: true });
fs.copyFileSync(bin, path.join(out, "rtsl"));
fs.chmodSync(path.join(out, "rtsl"), 0o755);
const strip = spawnSync("strip", ["--strip-debug", path.join(out, "rtsl")]);
const note = strip.status === 0 ? "debug information stripped" : "not stripped (no `strip`: apt install binutils)";
const size = fs.statSync(path.join(out, "rtsl")).size;
console.log(`server/rtsl <- ${bin}, ${(size / 2 ** 20).toFixed(1)} MiB, ${note}`);
