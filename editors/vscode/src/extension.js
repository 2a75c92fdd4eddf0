// VS Code client for the Coplan language server. Everything language-specific lives in the
// server (`coplan lsp`, JSON-RPC over stdio); this file only starts it and restarts it when its
// path changes.
'use strict';

const vscode = require('vscode');
const { LanguageClient } = require('vscode-languageclient/node');

const CLIENT_ID = 'coplan';
const CLIENT_NAME = 'Coplan Language Server';

/** @type {LanguageClient | undefined} */
let client;

function serverPath() {
  const configured = vscode.workspace.getConfiguration('coplan').get('server.path');
  return typeof configured === 'string' && configured.trim() !== '' ? configured.trim() : 'coplan';
}

function serverOptions() {
  const executable = { command: serverPath(), args: ['lsp'] };
  return { run: executable, debug: executable };
}

function clientOptions() {
  return {
    documentSelector: [
      { scheme: 'file', language: 'coplan' },
      { scheme: 'untitled', language: 'coplan' },
    ],
    synchronize: {
      // Imports make a file depend on others that may not be open.
      fileEvents: vscode.workspace.createFileSystemWatcher('**/*.task'),
    },
  };
}

async function startClient() {
  const command = serverPath();
  const next = new LanguageClient(CLIENT_ID, CLIENT_NAME, serverOptions(), clientOptions());
  client = next;
  try {
    await next.start();
  } catch (error) {
    if (client === next) client = undefined;
    const message = error && error.message ? error.message : String(error);
    const choice = await vscode.window.showErrorMessage(
      `Could not start the Coplan language server with "${command} lsp": ${message}. ` +
        'Set "coplan.server.path" to the coplan executable.',
      'Open Settings');
    if (choice === 'Open Settings') {
      await vscode.commands.executeCommand('workbench.action.openSettings', 'coplan.server.path');
    }
  }
}

async function stopClient() {
  const current = client;
  client = undefined;
  if (current) {
    try {
      await current.stop();
    } catch (_) {
      // A server that failed to start or already exited has nothing left to stop.
    }
  }
}

async function restartClient() {
  await stopClient();
  await startClient();
}

/** @param {vscode.ExtensionContext} context */
async function activate(context) {
  context.subscriptions.push(
    vscode.commands.registerCommand('coplan.restartServer', restartClient),
    vscode.workspace.onDidChangeConfiguration((event) => {
      if (event.affectsConfiguration('coplan.server.path')) restartClient();
    }),
    { dispose: () => stopClient() });
  await startClient();
}

function deactivate() {
  return stopClient();
}

module.exports = { activate, deactivate };
