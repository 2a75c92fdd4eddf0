// Runs the TextMate grammar over every .task file in the repository and over the snippets, and
// checks the language configuration's patterns. The scope-by-scope assertions live in
// tests/*.test.task; this catches a rule that misfires on real code.
'use strict';

const assert = require('node:assert/strict');
const fs = require('node:fs');
const path = require('node:path');
const test = require('node:test');
const vsctm = require('vscode-textmate');
const oniguruma = require('vscode-oniguruma');

const packageDir = path.join(__dirname, '..');
const repoRoot = path.join(packageDir, '..', '..');

let grammarPromise;
function loadGrammar() {
  if (!grammarPromise) {
    const wasm = fs.readFileSync(require.resolve('vscode-oniguruma/release/onig.wasm'));
    const onigLib = oniguruma.loadWASM(wasm.buffer.slice(wasm.byteOffset, wasm.byteOffset + wasm.byteLength))
      .then(() => ({
        createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
        createOnigString: (s) => new oniguruma.OnigString(s),
      }));
    const file = path.join(packageDir, 'syntaxes', 'coplan.tmLanguage.json');
    const registry = new vsctm.Registry({
      onigLib,
      loadGrammar: async () => vsctm.parseRawGrammar(fs.readFileSync(file, 'utf8'), file),
    });
    grammarPromise = registry.loadGrammar('source.coplan');
  }
  return grammarPromise;
}

/** Tokens of `text` as {line, text, scopes}, without pure white space. */
async function tokenize(text) {
  const grammar = await loadGrammar();
  const tokens = [];
  let stack = vsctm.INITIAL;
  text.split(/\r?\n/).forEach((line, index) => {
    const result = grammar.tokenizeLine(line, stack);
    for (const token of result.tokens) {
      const piece = line.slice(token.startIndex, token.endIndex);
      if (piece.trim() !== '') tokens.push({ line: index + 1, text: piece, scopes: token.scopes });
    }
    stack = result.ruleStack;
  });
  return tokens;
}

function taskFiles(dir) {
  const found = [];
  for (const entry of fs.readdirSync(dir, { withFileTypes: true })) {
    if (entry.name === 'node_modules' || entry.name.startsWith('.') || entry.name.startsWith('build')) {
      continue;
    }
    const full = path.join(dir, entry.name);
    if (entry.isDirectory()) found.push(...taskFiles(full));
    else if (entry.name.endsWith('.task') && !entry.name.endsWith('.test.task')) found.push(full);
  }
  return found;
}

function problems(tokens) {
  return tokens
    .filter((t) => t.scopes.length < 2 || t.scopes.some((s) => s.startsWith('invalid.')))
    .map((t) => `${t.line}: ${JSON.stringify(t.text)} ${t.scopes.join(' ')}`);
}

const corpus = ['stdlib', 'domains'].flatMap((d) => {
  const dir = path.join(repoRoot, d);
  return fs.existsSync(dir) ? taskFiles(dir) : [];
});

test('the repository has .task files to check', () => {
  assert.ok(corpus.length > 0, `no .task files under ${repoRoot}`);
});

for (const file of corpus) {
  test(`every token of ${path.relative(repoRoot, file)} is recognised`, async () => {
    const tokens = await tokenize(fs.readFileSync(file, 'utf8'));
    assert.deepEqual(problems(tokens), []);
    for (const t of tokens) {
      if (t.text.startsWith('///')) {
        assert.ok(t.scopes.includes('comment.line.documentation.coplan'), `${t.line}: ${t.text}`);
      }
    }
  });
}

test('every declaration keyword of the stool domain opens a declaration', async () => {
  const file = path.join(repoRoot, 'domains', 'stool', 'stool.task');
  if (!fs.existsSync(file)) return;
  const tokens = await tokenize(fs.readFileSync(file, 'utf8'));
  const declared = (scope) => tokens.filter((t) => t.scopes.includes(scope)).map((t) => t.text);
  assert.ok(declared('entity.name.function.operator.coplan').includes('mount'));
  assert.ok(declared('entity.name.function.task.coplan').includes('assemble_stool'));
  assert.ok(declared('entity.name.function.method.coplan').includes('bring_by_both_arms'));
  assert.ok(declared('entity.name.function.predicate.coplan').includes('oriented'));
  assert.ok(declared('variable.other.constant.object.coplan').includes('TO'));
  assert.ok(declared('variable.other.member.node.coplan').includes('ObjectPosition'));
});

// Fills every placeholder with its default text (or its first choice).
function expandSnippet(body) {
  let text = body.join('\n');
  let previous;
  do {
    previous = text;
    text = text
      .replace(/\$\{\d+:([^${}]*)\}/g, '$1')
      .replace(/\$\{\d+\|([^,|]*)[^|]*\|\}/g, '$1');
  } while (text !== previous);
  return text.replace(/\$\d+/g, '').replace(/\t/g, '  ');
}

test('snippets expand to code the grammar recognises', async () => {
  const snippets = JSON.parse(fs.readFileSync(path.join(packageDir, 'snippets', 'coplan.json'), 'utf8'));
  const prefixes = Object.values(snippets).flatMap((s) => [].concat(s.prefix));
  for (const wanted of ['operator', 'method', 'task-choose', 'bn', 'cpt', 'problem']) {
    assert.ok(prefixes.includes(wanted), `no snippet with prefix ${wanted}`);
  }
  for (const [name, snippet] of Object.entries(snippets)) {
    assert.ok(snippet.description, `${name} has no description`);
    const code = expandSnippet(snippet.body);
    assert.doesNotMatch(code, /\$/, `${name} leaves a placeholder: ${code}`);
    assert.deepEqual(problems(await tokenize(code)), [], `${name}:\n${code}`);
    const opens = (code.match(/[{(]/g) || []).length;
    const closes = (code.match(/[})]/g) || []).length;
    assert.equal(opens, closes, `${name} has unbalanced brackets:\n${code}`);
  }
});

test('the language configuration matches the language', () => {
  const config = JSON.parse(
    fs.readFileSync(path.join(packageDir, 'language-configuration.json'), 'utf8'));
  assert.equal(config.comments.lineComment, '//');
  assert.deepEqual(config.comments.blockComment, ['/*', '*/']);
  const words = 'größer_1 Straße α2 _x -0.25e3 a.b'.match(new RegExp(config.wordPattern, 'g'));
  assert.deepEqual(words, ['größer_1', 'Straße', 'α2', '_x', '-0.25e3', 'a', 'b']);
  const start = new RegExp(config.folding.markers.start);
  const end = new RegExp(config.folding.markers.end);
  assert.ok(start.test('bn Human {'));
  assert.ok(start.test('  do { // the steps'));
  assert.ok(!start.test('type Place = { workspace, table };'));
  assert.ok(end.test('  }'));
  assert.ok(new RegExp(config.indentationRules.increaseIndentPattern).test('  effect {'));
  assert.ok(new RegExp(config.indentationRules.decreaseIndentPattern).test('  }'));
});
