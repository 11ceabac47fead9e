// The preview pane: a webview beside the editor showing the active shader
// as the server renders it (`rtsl/frame`), following unsaved edits, with
// the parameters as controls and the time played, paused or scrubbed.

import * as crypto from "crypto";
import * as vscode from "vscode";
import type { LanguageClient } from "vscode-languageclient/node";

import { FrameLoop } from "./frameLoop";
import { previewHtml } from "./previewHtml";

interface Frame {
  png: string | null;
  problems: string[];
}

export class PreviewPane {
  private static current: PreviewPane | undefined;
  private readonly loop: FrameLoop<Frame>;
  /** Values set in the pane, by `object.name`. */
  private readonly values = new Map<string, { object: string; name: string; value: number[] }>();
  private disposables: vscode.Disposable[] = [];

  static show(context: vscode.ExtensionContext, client: () => LanguageClient | undefined, doc: vscode.TextDocument): void {
    if (PreviewPane.current) {
      PreviewPane.current.follow(doc);
      PreviewPane.current.panel.reveal(vscode.ViewColumn.Beside, true);
      return;
    }
    PreviewPane.current = new PreviewPane(context, client, doc);
  }

  private constructor(
    context: vscode.ExtensionContext,
    private readonly client: () => LanguageClient | undefined,
    private doc: vscode.TextDocument,
    private readonly panel = vscode.window.createWebviewPanel(
      "rtslPreview",
      "RTSL Preview",
      { viewColumn: vscode.ViewColumn.Beside, preserveFocus: true },
      { enableScripts: true, localResourceRoots: [vscode.Uri.joinPath(context.extensionUri, "media")] },
    ),
  ) {
    const script = panel.webview.asWebviewUri(vscode.Uri.joinPath(context.extensionUri, "media", "preview.js"));
    const nonce = crypto.randomBytes(16).toString("base64");
    panel.webview.html = previewHtml({ script: script.toString(), cspSource: panel.webview.cspSource, nonce });
    this.loop = new FrameLoop<Frame>({
      request: (t) => this.request(t),
      show: (f) => void panel.webview.postMessage({ type: "frame", ...f }),
      now: () => performance.now(),
      failed: (e) => void panel.webview.postMessage({ type: "frame", png: null, problems: [String(e)] }),
    });
    this.disposables.push(
      panel.onDidDispose(() => this.dispose()),
      panel.webview.onDidReceiveMessage((m) => this.message(m)),
      vscode.workspace.onDidChangeTextDocument((e) => {
        if (e.document.languageId === "rtsl") this.loop.changed();
      }),
      vscode.window.onDidChangeActiveTextEditor((e) => {
        if (e?.document.languageId === "rtsl") this.follow(e.document);
      }),
    );
  }

  private follow(doc: vscode.TextDocument): void {
    if (doc.uri.toString() === this.doc.uri.toString()) return;
    this.doc = doc;
    this.values.clear();
    this.panel.title = `RTSL Preview: ${vscode.workspace.asRelativePath(doc.uri)}`;
    this.loop.changed();
  }

  private async request(time: number): Promise<Frame> {
    const client = this.client();
    if (!client) return { png: null, problems: ["the language server is not running"] };
    return client.sendRequest<Frame>("rtsl/frame", {
      textDocument: { uri: this.doc.uri.toString() },
      time,
      size: [384, 384],
      params: [...this.values.values()],
    });
  }

  private message(m: { type: string; object?: string; name?: string; value?: number[]; time?: number }): void {
    switch (m.type) {
      case "ready":
        this.loop.changed();
        break;
      case "setParameter":
        if (m.object && m.name && m.value) {
          this.values.set(`${m.object}.${m.name}`, { object: m.object, name: m.name, value: m.value });
          this.loop.changed();
        }
        break;
      case "play":
      case "pause":
        this.loop.play(m.type === "play");
        break;
      case "time":
        if (typeof m.time === "number") this.loop.seek(m.time);
        break;
    }
  }

  private dispose(): void {
    this.loop.dispose();
    this.disposables.forEach((d) => d.dispose());
    this.disposables = [];
    PreviewPane.current = undefined;
  }
}
