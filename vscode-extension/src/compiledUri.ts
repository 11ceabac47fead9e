// Addresses of the compiled-output documents: `rtsl-compiled:/NAME?...`,
// one per target, shader and generated file.

export const SCHEME = "rtsl-compiled";

export const TARGETS = ["wgsl", "glsl", "arb", "nv30", "ir"] as const;

export interface Compiled {
  /** The source document's URI. */
  source: string;
  target: string;
  shader: string;
  /** The generated file's name (`flame.fp1`). */
  file: string;
}

export function encode(c: Compiled): { path: string; query: string } {
  const query = new URLSearchParams({ source: c.source, target: c.target, shader: c.shader, file: c.file });
  return { path: `/${c.file}`, query: query.toString() };
}

export function decode(query: string): Compiled | undefined {
  const q = new URLSearchParams(query);
  const [source, target, shader, file] = ["source", "target", "shader", "file"].map((k) => q.get(k));
  if (!source || !target || !shader || !file) return undefined;
  return { source, target, shader, file };
}
