// The VS Code client: starts `rtsl lsp` (the bundled binary, a configured
// one, or `rtsl` on PATH), maps the settings, shows the cost of the shader
// under the cursor in the status bar, the compiled output as virtual
// documents, and tells the server (and through it the preview windows)
// which shader is active.

import * as crypto from "crypto";
import * as fs from "fs";
import * as path from "path";
import { spawn } from "child_process";
import * as vscode from "vscode";
import { LanguageClient, LanguageClientOptions, ServerOptions } from "vscode-languageclient/node";

import { chooseServer } from "./serverPath";
import { serverSettings } from "./settings";
import { statusText, ShaderCost, Limits } from "./status";
import { SCHEME, TARGETS, encode, decode } from "./compiledUri";
import { MapEntry, generatedLines, runs, sourceLines } from "./sourceMap";
import { PreviewPane } from "./preview";
import { CostReport, costReportHtml } from "./costReport";
import { lightShaders, lightSettings } from "./lights";

let client: LanguageClient | undefined;
let output: vscode.LogOutputChannel;

function server(context: vscode.ExtensionContext): string {
  const bundled = path.join(context.extensionPath, "server", process.platform === "win32" ? "rtsl.exe" : "rtsl");
  const choice = chooseServer({
    setting: vscode.workspace.getConfiguration("rtsl").get<string>("server.path"),
    trusted: vscode.workspace.isTrusted,
    bundled,
    exists: (p) => fs.existsSync(p),
  });
  output.appendLine(`server: ${choice.command} (${choice.source})`);
  return choice.command;
}

function settings() {
  const cfg = vscode.workspace.getConfiguration("rtsl");
  return serverSettings((k) => cfg.get(k));
}

async function start(context: vscode.ExtensionContext): Promise<void> {
  const command = server(context);
  const serverOptions: ServerOptions = { command, args: ["lsp"] };
  const clientOptions: LanguageClientOptions = {
    documentSelector: [{ language: "rtsl" }],
    outputChannel: output,
    initializationOptions: { rtsl: settings() },
    middleware: {
      // The server's section, as the server reads it (empty lists left out).
      workspace: {
        configuration: (params) => params.items.map((i) => (i.section === "rtsl" ? settings() : null)),
      },
    },
  };
  client = new LanguageClient("rtsl", "RTSL", serverOptions, clientOptions);
  await client.start();
  activeDocument(vscode.window.activeTextEditor);
}

async function restart(context: vscode.ExtensionContext): Promise<void> {
  if (client) {
    await client.stop();
    client = undefined;
  }
  await start(context);
}

/** Tells the server the active shader (the preview windows follow it). */
function activeDocument(editor: vscode.TextEditor | undefined): void {
  if (client && editor?.document.languageId === "rtsl") {
    void client.sendNotification("rtsl/activeDocument", { uri: editor.document.uri.toString() });
  }
}

// The status bar: the shader under the cursor against the profile's limits.
const status = vscode.window.createStatusBarItem(vscode.StatusBarAlignment.Left, 10);
let statusTimer: NodeJS.Timeout | undefined;

async function shaderAt(editor: vscode.TextEditor): Promise<string | undefined> {
  const symbols = await vscode.commands.executeCommand<vscode.DocumentSymbol[]>(
    "vscode.executeDocumentSymbolProvider",
    editor.document.uri,
  );
  return symbols?.find((s) => s.range.contains(editor.selection.active))?.name;
}

async function updateStatus(): Promise<void> {
  const editor = vscode.window.activeTextEditor;
  if (!client || !editor || editor.document.languageId !== "rtsl") {
    status.hide();
    return;
  }
  try {
    const answer = await client.sendRequest<{
      profile: string;
      limits: { vertex: Limits; fragment: Limits } | null;
      shaders: ShaderCost[];
    }>("rtsl/cost", { textDocument: { uri: editor.document.uri.toString() } });
    const name = await shaderAt(editor);
    const shader = answer.shaders.find((s) => s.shader === name) ?? answer.shaders[0];
    if (!shader) {
      status.hide();
      return;
    }
    const limits = answer.limits ?? { vertex: {}, fragment: {} };
    const s = statusText(shader, answer.profile, limits);
    status.text = s.text;
    status.tooltip = s.tooltip;
    status.command = "rtsl.pickProfile";
    status.backgroundColor = s.over ? new vscode.ThemeColor("statusBarItem.warningBackground") : undefined;
    status.show();
  } catch {
    // The file does not compile now: its diagnostics say why.
    status.hide();
  }
}

function scheduleStatus(): void {
  if (statusTimer) clearTimeout(statusTimer);
  statusTimer = setTimeout(() => void updateStatus(), 300);
}

// Compiled output: one virtual document per target, shader and file.
interface CompiledFile {
  name: string;
  text: string;
  sourceMap: MapEntry[];
}
interface CompiledAnswer {
  shaders: { shader: string; target: string; files: CompiledFile[]; error?: string }[];
}

const changed = new vscode.EventEmitter<vscode.Uri>();
const openCompiled = new Map<string, CompiledFile>();

const provider: vscode.TextDocumentContentProvider = {
  onDidChange: changed.event,
  async provideTextDocumentContent(uri) {
    const c = decode(uri.query);
    if (!client || !c) return "";
    try {
      const answer = await client.sendRequest<CompiledAnswer>("rtsl/compiled", {
        textDocument: { uri: c.source },
        target: c.target,
        shader: c.shader,
      });
      const shader = answer.shaders.find((s) => s.shader === c.shader);
      const file = shader?.files.find((f) => f.name === c.file);
      if (!file) return shader?.error ? `// ${shader.error}\n` : `// ${c.file}: not generated now\n`;
      openCompiled.set(uri.toString(), file);
      return file.text;
    } catch (e) {
      return `// the shader does not compile now (${String(e)}); the last output is gone\n`;
    }
  },
};

async function showCompiled(): Promise<void> {
  const editor = vscode.window.activeTextEditor;
  if (!client || !editor || editor.document.languageId !== "rtsl") return;
  const target = await vscode.window.showQuickPick([...TARGETS], { placeHolder: "target" });
  if (!target) return;
  const source = editor.document.uri.toString();
  const answer = await client.sendRequest<CompiledAnswer>("rtsl/compiled", { textDocument: { uri: source }, target });
  const picks = answer.shaders.flatMap((s) => s.files.map((f) => ({ label: f.name, description: s.shader })));
  const pick = picks.length === 1 ? picks[0] : await vscode.window.showQuickPick(picks, { placeHolder: "file" });
  if (!pick) return;
  const { path: p, query } = encode({ source, target, shader: pick.description, file: pick.label });
  const doc = await vscode.workspace.openTextDocument(vscode.Uri.from({ scheme: SCHEME, path: p, query }));
  await vscode.window.showTextDocument(doc, { viewColumn: vscode.ViewColumn.Beside, preserveFocus: true });
}

// The generated lines of the selected source lines, highlighted.
const highlight = vscode.window.createTextEditorDecorationType({
  backgroundColor: new vscode.ThemeColor("editor.wordHighlightBackground"),
  isWholeLine: true,
});

function highlightGenerated(e: vscode.TextEditorSelectionChangeEvent): void {
  if (e.textEditor.document.uri.scheme === SCHEME) {
    highlightSource(e);
    return;
  }
  if (e.textEditor.document.languageId !== "rtsl") return;
  const source = e.textEditor.document.uri.toString();
  const sel = e.selections[0];
  for (const editor of vscode.window.visibleTextEditors) {
    const file = openCompiled.get(editor.document.uri.toString());
    if (!file || decode(editor.document.uri.query)?.source !== source) continue;
    const lines = generatedLines(file.sourceMap, source, sel.start.line, sel.end.line);
    const ranges = runs(lines).map(([a, b]) => new vscode.Range(a, 0, b, 0));
    editor.setDecorations(highlight, ranges);
  }
}

// And back: the source lines the selected generated lines come from.
function highlightSource(e: vscode.TextEditorSelectionChangeEvent): void {
  const file = openCompiled.get(e.textEditor.document.uri.toString());
  if (!file) return;
  const sel = e.selections[0];
  const lines = sourceLines(file.sourceMap, sel.start.line, sel.end.line);
  for (const editor of vscode.window.visibleTextEditors) {
    const mine = lines.get(editor.document.uri.toString());
    if (editor.document.uri.scheme === SCHEME || editor.document.languageId !== "rtsl") continue;
    const ranges = runs(mine ?? []).map(([a, b]) => new vscode.Range(a, 0, b, 0));
    editor.setDecorations(highlight, ranges);
  }
}

function refreshCompiled(doc: vscode.TextDocument): void {
  for (const editor of vscode.window.visibleTextEditors) {
    if (editor.document.uri.scheme === SCHEME && decode(editor.document.uri.query)?.source === doc.uri.toString()) {
      changed.fire(editor.document.uri);
    }
  }
}

/** `rtsl preview FILE`, the native window following the editor. */
function openPreviewWindow(context: vscode.ExtensionContext): void {
  const editor = vscode.window.activeTextEditor;
  if (!editor || editor.document.languageId !== "rtsl") return;
  const child = spawn(server(context), ["preview", editor.document.uri.fsPath], { detached: true, stdio: "ignore" });
  child.on("error", (e) => void vscode.window.showErrorMessage(`rtsl preview: ${e.message}`));
  child.unref();
}

/** A page with the shader's cost per stage and its costliest lines. */
async function showCostReport(): Promise<void> {
  const editor = vscode.window.activeTextEditor;
  if (!client || !editor || editor.document.languageId !== "rtsl") return;
  const source = editor.document.uri;
  let report: CostReport;
  try {
    report = await client.sendRequest<CostReport>("rtsl/cost", { textDocument: { uri: source.toString() } });
  } catch (e) {
    void vscode.window.showWarningMessage(`RTSL cost: ${String(e)}`);
    return;
  }
  const panel = vscode.window.createWebviewPanel("rtslCost", `RTSL Cost: ${path.basename(source.fsPath)}`, vscode.ViewColumn.Beside, {
    enableScripts: true,
  });
  panel.webview.html = costReportHtml(report, crypto.randomBytes(16).toString("base64"));
  panel.webview.onDidReceiveMessage(async (m: { type: string; file: string; line: number }) => {
    if (m.type !== "reveal") return;
    const file = path.isAbsolute(m.file) ? m.file : path.join(path.dirname(source.fsPath), path.basename(m.file));
    const doc = await vscode.workspace.openTextDocument(vscode.Uri.file(file));
    const at = new vscode.Position(Math.max(0, m.line - 1), 0);
    await vscode.window.showTextDocument(doc, { viewColumn: vscode.ViewColumn.One, selection: new vscode.Range(at, at) });
  });
}

/** Picks the lights to bind from the light shaders of the workspace. */
async function pickLights(): Promise<void> {
  const found: { label: string; description: string; name: string; file: string }[] = [];
  for (const uri of await vscode.workspace.findFiles("**/*.rtsl", "**/{node_modules,target}/**", 5000)) {
    const text = Buffer.from(await vscode.workspace.fs.readFile(uri)).toString("utf8");
    for (const name of lightShaders(text)) {
      found.push({ label: name, description: vscode.workspace.asRelativePath(uri), name, file: uri.fsPath });
    }
  }
  if (found.length === 0) {
    void vscode.window.showInformationMessage("No light shaders in the workspace.");
    return;
  }
  const chosen = await vscode.window.showQuickPick(found, { canPickMany: true, placeHolder: "lights to bind" });
  if (!chosen) return;
  const s = lightSettings(chosen);
  const cfg = vscode.workspace.getConfiguration("rtsl");
  await cfg.update("lights", s.lights, vscode.ConfigurationTarget.Workspace);
  await cfg.update("lightFiles", s.lightFiles, vscode.ConfigurationTarget.Workspace);
}

async function pickProfile(): Promise<void> {
  const profile = await vscode.window.showQuickPick(["nv30", "arb", "modern"], { placeHolder: "hardware profile" });
  if (profile) await vscode.workspace.getConfiguration("rtsl").update("profile", profile, true);
}

export async function activate(context: vscode.ExtensionContext): Promise<void> {
  output = vscode.window.createOutputChannel("RTSL", { log: true });
  context.subscriptions.push(
    output,
    status,
    vscode.commands.registerCommand("rtsl.restartServer", () => restart(context)),
    vscode.commands.registerCommand("rtsl.showCompiled", showCompiled),
    vscode.commands.registerCommand("rtsl.openPreviewWindow", () => openPreviewWindow(context)),
    vscode.commands.registerCommand("rtsl.showPreview", () => {
      const doc = vscode.window.activeTextEditor?.document;
      if (doc?.languageId === "rtsl") PreviewPane.show(context, () => client, doc);
    }),
    vscode.commands.registerCommand("rtsl.pickProfile", pickProfile),
    vscode.commands.registerCommand("rtsl.showCostReport", showCostReport),
    vscode.commands.registerCommand("rtsl.pickLights", pickLights),
    vscode.workspace.registerTextDocumentContentProvider(SCHEME, provider),
    vscode.window.onDidChangeActiveTextEditor((e) => {
      activeDocument(e);
      scheduleStatus();
    }),
    vscode.window.onDidChangeTextEditorSelection((e) => {
      highlightGenerated(e);
      scheduleStatus();
    }),
    vscode.workspace.onDidChangeTextDocument((e) => {
      if (e.document.languageId !== "rtsl") return;
      refreshCompiled(e.document);
      scheduleStatus();
    }),
    vscode.workspace.onDidChangeConfiguration(async (e) => {
      if (!e.affectsConfiguration("rtsl")) return;
      if (e.affectsConfiguration("rtsl.server.path")) {
        await restart(context);
      } else if (client) {
        await client.sendNotification("workspace/didChangeConfiguration", { settings: { rtsl: settings() } });
        scheduleStatus();
      }
    }),
  );
  await start(context);
  scheduleStatus();
}

export async function deactivate(): Promise<void> {
  await client?.stop();
}
