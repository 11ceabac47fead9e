// The preview pane's page: a picture, the problems under it, time controls
// and the parameters as controls (media/preview.js fills them in from the
// frames the extension posts).

export interface PageInputs {
  /** media/preview.js as the webview may load it. */
  script: string;
  /** The webview's `cspSource`. */
  cspSource: string;
  /** A fresh nonce for the page's scripts. */
  nonce: string;
}

export function previewHtml(p: PageInputs): string {
  const csp = [
    "default-src 'none'",
    `img-src ${p.cspSource} data:`,
    `style-src ${p.cspSource} 'unsafe-inline'`,
    `script-src 'nonce-${p.nonce}'`,
  ].join("; ");
  return `<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="UTF-8">
<meta http-equiv="Content-Security-Policy" content="${csp}">
<meta name="viewport" content="width=device-width, initial-scale=1.0">
<title>RTSL Preview</title>
<style>
  body { font-family: var(--vscode-font-family, sans-serif); color: var(--vscode-foreground, #ccc);
         background: var(--vscode-editor-background, #1e1e1e); margin: 8px; }
  #frame { image-rendering: pixelated; border: 1px solid #444; display: block; }
  #frame.stale { opacity: 0.6; }
  #problems { color: var(--vscode-errorForeground, #f48771); font-family: monospace; white-space: pre-wrap; }
  .row { display: flex; gap: 8px; align-items: center; margin: 2px 0; }
  .row label { min-width: 9em; }
  .kind { opacity: 0.7; min-width: 11em; }
  input[type=number] { width: 4em; }
</style>
</head>
<body>
<div class="row">
  <button id="play" type="button">pause</button>
  <input id="time" type="range" min="0" max="60" step="0.01" value="0" aria-label="time">
  <span id="timeText">0.00 s</span>
</div>
<img id="frame" alt="the rendered frame">
<div id="problems"></div>
<div id="parameters"></div>
<script nonce="${p.nonce}" src="${p.script}"></script>
</body>
</html>`;
}
