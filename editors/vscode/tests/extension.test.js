// Checks how the client starts the language server, with stand-ins for the `vscode` API and
// `vscode-languageclient`, so it runs under plain node without either package.
'use strict';

const assert = require('node:assert/strict');
const Module = require('node:module');
const path = require('node:path');
const test = require('node:test');

function loadExtension(settings) {
  const events = { clients: [], errors: [], commands: new Map(), configListeners: [] };

  class FakeLanguageClient {
    constructor(id, name, serverOptions, clientOptions) {
      Object.assign(this, { id, name, serverOptions, clientOptions, running: false });
      events.clients.push(this);
    }
    async start() {
      if (settings.failStart) throw new Error('spawn coplan ENOENT');
      this.running = true;
    }
    async stop() {
      this.running = false;
    }
  }

  const vscode = {
    workspace: {
      getConfiguration: (section) => ({
        get: (key) => settings[`${section}.${key}`],
      }),
      createFileSystemWatcher: (glob) => ({ glob }),
      onDidChangeConfiguration: (listener) => {
        events.configListeners.push(listener);
        return { dispose() {} };
      },
    },
    window: {
      showErrorMessage: async (message) => {
        events.errors.push(message);
        return undefined;
      },
    },
    commands: {
      registerCommand: (name, handler) => {
        events.commands.set(name, handler);
        return { dispose() {} };
      },
      executeCommand: async () => undefined,
    },
  };

  const stubs = {
    vscode,
    'vscode-languageclient/node': { LanguageClient: FakeLanguageClient },
  };
  const originalLoad = Module._load;
  Module._load = function load(request, parent, isMain) {
    if (Object.prototype.hasOwnProperty.call(stubs, request)) return stubs[request];
    return originalLoad.call(this, request, parent, isMain);
  };
  const file = path.join(__dirname, '..', 'src', 'extension.js');
  delete require.cache[file];
  try {
    return { extension: require(file), events };
  } finally {
    Module._load = originalLoad;
  }
}

function fakeContext() {
  return { subscriptions: [] };
}

test('starts `coplan lsp` over stdio for coplan documents', async () => {
  const { extension, events } = loadExtension({});
  await extension.activate(fakeContext());
  assert.equal(events.clients.length, 1);
  const [client] = events.clients;
  assert.equal(client.id, 'coplan');
  assert.deepEqual(client.serverOptions.run, { command: 'coplan', args: ['lsp'] });
  assert.deepEqual(client.serverOptions.debug, client.serverOptions.run);
  assert.equal(client.serverOptions.run.transport, undefined, 'an executable defaults to stdio');
  assert.ok(client.clientOptions.documentSelector.length > 0);
  for (const selector of client.clientOptions.documentSelector) {
    assert.equal(selector.language, 'coplan');
  }
  assert.equal(client.clientOptions.synchronize.fileEvents.glob, '**/*.task');
  assert.ok(client.running);
  await extension.deactivate();
  assert.ok(!client.running);
});

test('uses coplan.server.path', async () => {
  const { extension, events } = loadExtension({ 'coplan.server.path': '/opt/coplan/bin/coplan' });
  await extension.activate(fakeContext());
  assert.deepEqual(events.clients[0].serverOptions.run, {
    command: '/opt/coplan/bin/coplan',
    args: ['lsp'],
  });
  await extension.deactivate();
});

test('falls back to `coplan` for an empty path', async () => {
  const { extension, events } = loadExtension({ 'coplan.server.path': '  ' });
  await extension.activate(fakeContext());
  assert.equal(events.clients[0].serverOptions.run.command, 'coplan');
  await extension.deactivate();
});

test('reports a server that cannot be started instead of throwing', async () => {
  const { extension, events } = loadExtension({ failStart: true });
  await extension.activate(fakeContext());
  assert.equal(events.errors.length, 1);
  assert.match(events.errors[0], /coplan lsp/);
  assert.match(events.errors[0], /coplan\.server\.path/);
  await extension.deactivate();
});

test('restarts the server when its path changes and on the restart command', async () => {
  const settings = {};
  const { extension, events } = loadExtension(settings);
  await extension.activate(fakeContext());
  settings['coplan.server.path'] = '/usr/local/bin/coplan';
  for (const listener of events.configListeners) {
    listener({ affectsConfiguration: (key) => key === 'coplan.server.path' });
  }
  await new Promise((resolve) => setImmediate(resolve));
  assert.equal(events.clients.length, 2);
  assert.ok(!events.clients[0].running);
  assert.equal(events.clients[1].serverOptions.run.command, '/usr/local/bin/coplan');
  assert.ok(events.clients[1].running);

  for (const listener of events.configListeners) {
    listener({ affectsConfiguration: (key) => key === 'editor.tabSize' });
  }
  await events.commands.get('coplan.restartServer')();
  assert.equal(events.clients.length, 3);
  assert.ok(!events.clients[1].running);
  assert.ok(events.clients[2].running);
  await extension.deactivate();
});

test('the manifest matches what the client expects', () => {
  const manifest = require('../package.json');
  const [language] = manifest.contributes.languages;
  assert.equal(language.id, 'coplan');
  assert.deepEqual(language.extensions, ['.task']);
  assert.equal(manifest.contributes.grammars[0].scopeName, 'source.coplan');
  assert.equal(
    manifest.contributes.configuration.properties['coplan.server.path'].default, 'coplan');
  assert.ok(manifest.activationEvents.includes('onLanguage:coplan'));
  assert.ok(manifest.dependencies['vscode-languageclient'].startsWith('^8.'));
  const commands = manifest.contributes.commands.map((c) => c.command);
  assert.ok(commands.includes('coplan.restartServer'));
});
