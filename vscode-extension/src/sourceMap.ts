// The generated code's source map (`rtsl/compiled`): which generated lines
// come from the selected source lines, and back.

export interface MapEntry {
  /** 0-based line in the generated text. */
  outputLine: number;
  uri: string;
  /** 0-based line in the source file. */
  line: number;
}

/** Generated lines computing something of source lines `first..=last` of `uri`. */
export function generatedLines(map: MapEntry[], uri: string, first: number, last: number): number[] {
  const lines = map.filter((e) => e.uri === uri && e.line >= first && e.line <= last).map((e) => e.outputLine);
  return [...new Set(lines)].sort((a, b) => a - b);
}

/** The source lines (per file) that generated lines `first..=last` come from. */
export function sourceLines(map: MapEntry[], first: number, last: number): Map<string, number[]> {
  const out = new Map<string, number[]>();
  for (const e of map) {
    if (e.outputLine < first || e.outputLine > last) continue;
    const lines = out.get(e.uri) ?? [];
    if (!lines.includes(e.line)) lines.push(e.line);
    out.set(e.uri, lines);
  }
  for (const lines of out.values()) lines.sort((a, b) => a - b);
  return out;
}

/** Consecutive lines as ranges `[first, last]`, for decorations. */
export function runs(lines: number[]): [number, number][] {
  const out: [number, number][] = [];
  for (const l of lines) {
    const last = out[out.length - 1];
    if (last && l === last[1] + 1) last[1] = l;
    else out.push([l, l]);
  }
  return out;
}
