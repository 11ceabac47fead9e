// The extension's settings as the server reads them
// (docs/lsp-extensions.md, "Settings").

/** What `vscode.workspace.getConfiguration("rtsl").get` answers. */
export type Get = (key: string) => unknown;

export interface ServerSettings {
  profile?: string;
  include?: string[];
  lightFiles?: string[];
  lights?: string[];
  deformation?: string;
}

const PROFILES = ["nv30", "arb", "modern"];

function strings(v: unknown): string[] | undefined {
  if (!Array.isArray(v)) return undefined;
  const out = v.filter((x): x is string => typeof x === "string" && x.trim() !== "").map((x) => x.trim());
  return out.length > 0 ? out : undefined;
}

/**
 * Only what the user set: an empty list would replace the project's
 * `rtsl.toml` (its lights, say) with nothing.
 */
export function serverSettings(get: Get): ServerSettings {
  const out: ServerSettings = {};
  const profile = get("profile");
  if (typeof profile === "string" && PROFILES.includes(profile)) out.profile = profile;
  for (const key of ["include", "lightFiles", "lights"] as const) {
    const v = strings(get(key));
    if (v) out[key] = v;
  }
  const deformation = get("deformation");
  if (typeof deformation === "string" && deformation.trim() !== "") out.deformation = deformation.trim();
  return out;
}
