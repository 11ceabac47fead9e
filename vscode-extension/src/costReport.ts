// The cost report: each shader's figures per stage against the profile's
// limits, and its costliest source lines with a bar per stage (the
// `rtsl/cost` answer as a page; a click on a line asks to reveal it).

import type { Limits } from "./status";

export interface StageFigures {
  instructions: number;
  alu: number;
  tex: number;
  temporaries: number;
  interpolants: number;
  textures: number;
}

export interface LineCost {
  file: string;
  /** 1-based. */
  line: number;
  vertex: number;
  fragment: number;
}

export interface CostReport {
  profile: string;
  limits: { vertex: Limits; fragment: Limits } | null;
  shaders: { shader: string; cost: { vertex: StageFigures; fragment: StageFigures; host_operations: number; lines: LineCost[] } }[];
}

function esc(s: string): string {
  return s.replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c] as string);
}

function figure(n: number, limit: number | undefined | null): string {
  const over = limit !== undefined && limit !== null && n > limit;
  const text = limit === undefined || limit === null ? `${n}` : `${n}/${limit}`;
  return `<td class="${over ? "over" : ""}">${text}</td>`;
}

/** The page; `lines` of each shader are capped at `maxLines`. */
export function costReportHtml(r: CostReport, nonce: string, maxLines = 30): string {
  const parts: string[] = [];
  for (const s of r.shaders) {
    const c = s.cost;
    parts.push(`<h2>${esc(s.shader)} <small>on ${esc(r.profile)}</small></h2>`);
    parts.push("<table><tr><th>stage</th><th>instructions</th><th>alu</th><th>tex</th><th>temporaries</th><th>interpolants</th><th>textures</th></tr>");
    for (const stage of ["vertex", "fragment"] as const) {
      const f = c[stage];
      const l: Limits = r.limits?.[stage] ?? {};
      parts.push(
        `<tr><td>${stage}</td>${figure(f.instructions, l.instructions)}<td>${f.alu}</td><td>${f.tex}</td>` +
          `${figure(f.temporaries, l.temporaries)}${figure(f.interpolants, l.interpolants)}${figure(f.textures, l.textures)}</tr>`,
      );
    }
    parts.push(`</table><p>host: ${c.host_operations} operations per draw</p>`);
    const lines = c.lines.slice(0, maxLines);
    const most = Math.max(1, ...lines.map((l) => Math.max(l.vertex, l.fragment)));
    parts.push('<table class="lines"><tr><th>line</th><th>vertex</th><th>fragment</th></tr>');
    for (const l of lines) {
      const bar = (n: number, kind: string) =>
        `<td><span class="bar ${kind}" style="width:${Math.round((100 * n) / most)}px"></span> ${n}</td>`;
      parts.push(
        `<tr class="line" data-file="${esc(l.file)}" data-line="${l.line}"><td>${esc(l.file.split("/").pop() ?? l.file)}:${l.line}</td>` +
          `${bar(l.vertex, "vertex")}${bar(l.fragment, "fragment")}</tr>`,
      );
    }
    parts.push("</table>");
  }
  return `<!DOCTYPE html><html lang="en"><head><meta charset="UTF-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; style-src 'unsafe-inline'; script-src 'nonce-${nonce}'">
<title>RTSL Cost</title>
<style>
  body { font-family: var(--vscode-font-family, sans-serif); color: var(--vscode-foreground, #ccc); }
  td, th { padding: 1px 8px; text-align: left; }
  .over { color: var(--vscode-errorForeground, #f48771); font-weight: bold; }
  .bar { display: inline-block; height: 0.8em; }
  .bar.vertex { background: #5cbf6a; } .bar.fragment { background: #e0894f; }
  tr.line { cursor: pointer; }
</style></head><body>
${parts.join("\n")}
<script nonce="${nonce}">
  const vscode = acquireVsCodeApi();
  for (const row of document.querySelectorAll("tr.line")) {
    row.addEventListener("click", () => vscode.postMessage({ type: "reveal", file: row.dataset.file, line: Number(row.dataset.line) }));
  }
</script>
</body></html>`;
}
