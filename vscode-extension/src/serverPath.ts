// Which `rtsl` binary runs the language server.

export interface ServerChoice {
  command: string;
  /** Where it came from, for the output channel. */
  source: "setting" | "bundled" | "PATH";
}

export interface ServerInputs {
  /** `rtsl.server.path` (machine scope). */
  setting: string | undefined;
  /** Whether the workspace is trusted: only then is the setting used. */
  trusted: boolean;
  /** The binary the platform VSIX carries. */
  bundled: string;
  exists: (path: string) => boolean;
}

/**
 * The setting when it is set and the workspace trusted (a checked-in
 * `.vscode/settings.json` must not pick a binary to run), else the bundled
 * binary, else `rtsl` on PATH.
 */
export function chooseServer(i: ServerInputs): ServerChoice {
  const setting = i.setting?.trim();
  if (setting && i.trusted) {
    return { command: setting, source: "setting" };
  }
  if (i.exists(i.bundled)) {
    return { command: i.bundled, source: "bundled" };
  }
  return { command: "rtsl", source: "PATH" };
}
