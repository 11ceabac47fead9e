// The light shaders a file defines (for the light binding picker).

/** The text without comments, newlines kept (so lines stay lines). */
function uncommented(text: string): string {
  return text.replace(/\/\*[\s\S]*?(\*\/|$)|\/\/[^\n]*/g, (c) => c.replace(/[^\n]/g, " "));
}

/** The names of the `light shader` definitions in `text`, in order. */
export function lightShaders(text: string): string[] {
  const out: string[] = [];
  for (const m of uncommented(text).matchAll(/\blight\s+shader\s+[A-Za-z_]\w*\s+([A-Za-z_]\w*)\s*\(/g)) {
    out.push(m[1]);
  }
  return out;
}

/** The settings a choice of lights gives: their names and their files. */
export function lightSettings(chosen: { name: string; file: string }[]): { lights: string[]; lightFiles: string[] } {
  return { lights: chosen.map((c) => c.name), lightFiles: [...new Set(chosen.map((c) => c.file))] };
}
