#!/usr/bin/env node
// Writes coplan.tmLanguage.json beside this file from the rules below. The identifier pattern is
// spelled out dozens of times in the grammar, so the JSON is generated rather than edited by hand.
//
//   node syntaxes/generate.js          rewrite the JSON
//   node syntaxes/generate.js --check  exit 1 if the committed JSON differs from the rules
//
// Lexical facts mirrored from grammar/coplan/grammar.hpp:
// - identifiers start with an ASCII letter, '_' or any non-ASCII code point and go on with ASCII
//   letters, digits, '_' or non-ASCII code points;
// - only not/and/or/forall/exists/true/false/when are reserved. Every other keyword is a keyword
//   only where the grammar expects one, so a keyword directly followed by '(', ',', ')', ':', ';',
//   '=' or '.' is taken as a name (a predicate called `state`, a parameter called `node`);
// - `//` line comments, `/* */` block comments (not nested), strings with the escapes \" \\ \n \t
//   and no line breaks, numbers with an optional leading '-', fraction and exponent.
'use strict';

const fs = require('fs');
const path = require('path');

const ID_FIRST = '[A-Za-z_]|[^\\x00-\\x7F]';
const ID_CHAR = '[A-Za-z0-9_]|[^\\x00-\\x7F]';
const ID = `(?:${ID_FIRST})(?:${ID_CHAR})*`;
const BEFORE = `(?<!${ID_CHAR})`;
const AFTER = `(?!${ID_CHAR})`;
// A keyword followed by one of these is a name used as a term, a parameter or a BN node.
const NOT_A_NAME = '(?!\\s*[(,):;=.])';

const word = (w) => `${BEFORE}${w}${AFTER}`;
const words = (ws) => `${BEFORE}(?:${ws.join('|')})${AFTER}`;
const ident = `${BEFORE}${ID}`;

const DECLARATION_KEYWORDS = [
  'domain', 'type', 'kind', 'object', 'agent', 'predicate', 'state', 'operator', 'task', 'method',
  'bn', 'node', 'cpt', 'problem', 'init',
];
const CLAUSE_KEYWORDS = [
  'pre', 'effect', 'duration', 'attempts', 'variant', 'given', 'among', 'choose', 'threshold',
  'for', 'case', 'vars', 'by', 'can', 'probabilities', 'counts', 'tasks',
];
const BLOCK_KEYWORDS = ['do', 'parallel', 'sequence'];

const S = (name) => `${name}.coplan`;
const cap = (...names) => {
  const captures = {};
  names.forEach((n, i) => {
    if (n) captures[String(i + 1)] = { name: S(n) };
  });
  return captures;
};

// `keyword name`: the keyword and the entity it declares.
const declaration = (kw, entity) => ({
  match: `(${word(kw)})\\s+(${ID})`,
  captures: cap(`storage.type.${kw}`, entity),
});

// Keywords that open a list running to the next ';', '{' or '}'.
const listAfter = (kw, itemScope) => ({
  begin: `(${word(kw)})${NOT_A_NAME}`,
  beginCaptures: cap('keyword.other.clause'),
  end: '(?=[;{}])',
  patterns: [
    { include: '#comments' },
    { include: '#punctuation' },
    { match: ident, name: S(itemScope) },
  ],
});

// `{ a, b, c }`, after `opener` (one capture group) when given: the values of an enumerated type
// or of a BN node.
const valueSet = (opener, openerScope) => ({
  begin: opener ? `${opener}\\s*(\\{)` : '\\{',
  beginCaptures: opener
    ? cap(openerScope, 'punctuation.section.block.begin')
    : { 0: { name: S('punctuation.section.block.begin') } },
  end: '\\}',
  endCaptures: { 0: { name: S('punctuation.section.block.end') } },
  patterns: [
    { include: '#comments' },
    { include: '#punctuation' },
    { match: ident, name: S('variable.other.enummember') },
  ],
});

const grammar = {
  name: 'Coplan',
  scopeName: 'source.coplan',
  fileTypes: ['task'],
  patterns: [
    { include: '#comments' },
    { include: '#strings' },
    { include: '#declarations' },
    { include: '#clauses' },
    { include: '#bn-reference' },
    { include: '#annotations' },
    { include: '#cpt-row-key' },
    { include: '#statement-pre' },
    { include: '#reserved' },
    { include: '#call' },
    { include: '#keywords' },
    { include: '#numbers' },
    { include: '#operators' },
    { include: '#punctuation' },
    { include: '#identifier' },
  ],
  repository: {
    comments: {
      patterns: [
        {
          match: '(///)(?!/).*$\\n?',
          name: S('comment.line.documentation'),
          captures: cap('punctuation.definition.comment'),
        },
        {
          match: '(//).*$\\n?',
          name: S('comment.line.double-slash'),
          captures: cap('punctuation.definition.comment'),
        },
        {
          begin: '/\\*',
          end: '\\*/',
          name: S('comment.block'),
          beginCaptures: { 0: { name: S('punctuation.definition.comment.begin') } },
          endCaptures: { 0: { name: S('punctuation.definition.comment.end') } },
        },
      ],
    },
    strings: {
      patterns: [
        {
          begin: '"',
          end: '"|$',
          name: S('string.quoted.double'),
          beginCaptures: { 0: { name: S('punctuation.definition.string.begin') } },
          endCaptures: { 0: { name: S('punctuation.definition.string.end') } },
          patterns: [
            { match: '\\\\["\\\\nt]', name: S('constant.character.escape') },
            { match: '\\\\.?', name: S('invalid.illegal.escape') },
          ],
        },
      ],
    },
    declarations: {
      patterns: [
        { match: `(${word('import')})`, captures: cap('keyword.control.import') },
        declaration('domain', 'entity.name.namespace.domain'),
        declaration('type', 'entity.name.type'),
        declaration('kind', 'entity.name.type.kind'),
        {
          // `object a, b : T;` names several objects before the colon.
          begin: `(${word('object')})(?=\\s+(?:${ID}))`,
          beginCaptures: cap('storage.type.object'),
          end: '(?=[:;{}])',
          patterns: [
            { include: '#comments' },
            { include: '#punctuation' },
            { match: ident, name: S('variable.other.constant.object') },
          ],
        },
        declaration('agent', 'variable.other.constant.agent'),
        declaration('predicate', 'entity.name.function.predicate'),
        declaration('state', 'entity.name.function.state'),
        declaration('operator', 'entity.name.function.operator'),
        declaration('task', 'entity.name.function.task'),
        {
          // `method m for t(a, b)`: the task's arguments are the method's parameters.
          begin: `(${word('method')})\\s+(${ID})\\s+(${word('for')})\\s+(${ID})\\s*(\\()`,
          beginCaptures: cap(
            'storage.type.method', 'entity.name.function.method', 'keyword.other.clause',
            'entity.name.function.task', 'punctuation.section.parens.begin'),
          end: '\\)',
          endCaptures: { 0: { name: S('punctuation.section.parens.end') } },
          patterns: [
            { include: '#comments' },
            { include: '#punctuation' },
            { match: ident, name: S('variable.parameter') },
          ],
        },
        {
          match: `(${word('method')})\\s+(${ID})(?:\\s+(${word('for')})\\s+(${ID}))?`,
          captures: cap(
            'storage.type.method', 'entity.name.function.method', 'keyword.other.clause',
            'entity.name.function.task'),
        },
        declaration('bn', 'entity.name.type.bn'),
        {
          // `node N : T given P, Q;` or `node N { v, w } given P;`, possibly over several lines.
          begin: `(${word('node')})\\s+(${ID})`,
          beginCaptures: cap('storage.type.node', 'entity.name.variable.node'),
          end: ';|(?=\\})',
          endCaptures: { 0: { name: S('punctuation.terminator.statement') } },
          patterns: [
            { include: '#comments' },
            valueSet(),
            { include: '#given' },
            { include: '#annotations' },
            { include: '#punctuation' },
            { include: '#identifier' },
          ],
        },
        {
          match: `(${word('cpt')})\\s+(${ID})\\s*(\\.)\\s*(${ID})`,
          captures: cap(
            'storage.type.cpt', 'entity.name.type.bn', 'punctuation.accessor',
            'variable.other.member.node'),
        },
        {
          match: `(${word('cpt')})\\s+(${ID})`,
          captures: cap('storage.type.cpt', 'variable.other.member.node'),
        },
        {
          match: `(${word('problem')})\\s+(${ID})(?:\\s+(${word('for')})\\s+(${ID}))?`,
          captures: cap(
            'storage.type.problem', 'entity.name.namespace.problem', 'keyword.other.clause',
            'entity.name.namespace.domain'),
        },
      ],
    },
    clauses: {
      patterns: [
        {
          match: `(${word('case')})\\s+(${ID})`,
          captures: cap('keyword.other.clause', 'variable.other.enummember'),
        },
        listAfter('can', 'entity.name.function.operator'),
        listAfter('by', 'variable.parameter'),
        valueSet(`(${word('among')})`, 'keyword.other.clause'),
        valueSet('(=)', 'keyword.operator.assignment'),
        { include: '#given' },
      ],
    },
    // `given` in a BN query (`given Node = term, ...`) or among a node's parents (`given P, Q`).
    given: {
      begin: `(${word('given')})${NOT_A_NAME}`,
      beginCaptures: cap('keyword.other.clause'),
      end: `(?=[;{}]|${words(['threshold', 'among'])})`,
      patterns: [
        { include: '#comments' },
        {
          begin: '(=)(?!=)',
          beginCaptures: cap('keyword.operator.assignment'),
          end: `(?=[,;{}]|${words(['threshold', 'among'])})`,
          patterns: [{ include: '#term' }],
        },
        { include: '#punctuation' },
        { match: ident, name: S('variable.other.member.node') },
      ],
    },
    // A term on the right of a binding; commas inside its arguments do not end the binding.
    term: {
      patterns: [
        { include: '#comments' },
        { include: '#strings' },
        { include: '#numbers' },
        { include: '#reserved' },
        {
          begin: `(${ident})\\s*(\\()`,
          beginCaptures: cap('entity.name.function.call', 'punctuation.section.parens.begin'),
          end: '\\)',
          endCaptures: { 0: { name: S('punctuation.section.parens.end') } },
          patterns: [{ include: '#term' }, { include: '#punctuation' }],
        },
        { include: '#identifier' },
      ],
    },
    'bn-reference': {
      match: `(${ident})\\s*(\\.)\\s*(${ID})`,
      name: S('meta.reference.bn'),
      captures: cap('entity.name.type.bn', 'punctuation.accessor', 'variable.other.member.node'),
    },
    // `name: Type` in parameter lists and `vars`; `: Type` after a type, kind, object, agent,
    // state or node.
    annotations: {
      patterns: [
        {
          match: `(${ident})\\s*(:)\\s*(${ID})`,
          captures: cap('variable.parameter', 'keyword.operator.type.annotation', 'entity.name.type'),
        },
        {
          match: `(:)\\s*(${ID})`,
          captures: cap('keyword.operator.type.annotation', 'entity.name.type'),
        },
      ],
    },
    // `v, w: 0.2, 0.8;` in a table: the parents' values, then the numbers.
    'cpt-row-key': {
      patterns: [
        {
          match: `${ident}(?=\\s*(?:,\\s*(?:${ID})\\s*)*:\\s*[-0-9])`,
          name: S('variable.other.enummember'),
        },
        { match: ':(?=\\s*[-0-9])', name: S('punctuation.separator.key-value') },
      ],
    },
    // `pre (a or b);` opens a clause even though `pre` is followed by a parenthesis.
    'statement-pre': {
      match: `(?:^|(?<=[;{}]))\\s*(${word('pre')})`,
      captures: cap('keyword.other.clause'),
    },
    reserved: {
      patterns: [
        { match: words(['not', 'and', 'or']), name: S('keyword.operator.logical') },
        { match: words(['forall', 'exists']), name: S('keyword.operator.quantifier') },
        { match: word('when'), name: S('keyword.control.conditional') },
        { match: words(['true', 'false']), name: S('constant.language.boolean') },
      ],
    },
    call: {
      match: `${ident}(?=\\s*\\()`,
      name: S('entity.name.function.call'),
    },
    keywords: {
      patterns: [
        ...DECLARATION_KEYWORDS.map((kw) => ({
          match: `${word(kw)}${NOT_A_NAME}`,
          name: S(`storage.type.${kw}`),
        })),
        { match: `${words(CLAUSE_KEYWORDS)}${NOT_A_NAME}`, name: S('keyword.other.clause') },
        { match: `${words(BLOCK_KEYWORDS)}${NOT_A_NAME}`, name: S('keyword.control') },
      ],
    },
    numbers: {
      patterns: [
        {
          match: `${BEFORE}(?<!\\.)-?[0-9]+(?:\\.[0-9]+(?:[eE][+-]?[0-9]+)?|[eE][+-]?[0-9]+)${AFTER}`,
          name: S('constant.numeric.float'),
        },
        {
          match: `${BEFORE}(?<!\\.)-?[0-9]+${AFTER}(?!\\.[0-9])`,
          name: S('constant.numeric.integer'),
        },
      ],
    },
    operators: {
      patterns: [
        { match: '==|!=', name: S('keyword.operator.comparison') },
        { match: '=', name: S('keyword.operator.assignment') },
        { match: ':', name: S('keyword.operator.colon') },
      ],
    },
    punctuation: {
      patterns: [
        { match: ';', name: S('punctuation.terminator.statement') },
        { match: ',', name: S('punctuation.separator.comma') },
        { match: '\\.', name: S('punctuation.accessor') },
        { match: '\\{', name: S('punctuation.section.block.begin') },
        { match: '\\}', name: S('punctuation.section.block.end') },
        { match: '\\(', name: S('punctuation.section.parens.begin') },
        { match: '\\)', name: S('punctuation.section.parens.end') },
      ],
    },
    identifier: {
      match: ident,
      name: S('variable.other'),
    },
  },
};

const text = `${JSON.stringify(grammar, null, 2)}\n`;
const target = path.join(__dirname, 'coplan.tmLanguage.json');

if (process.argv.includes('--check')) {
  const current = fs.existsSync(target) ? fs.readFileSync(target, 'utf8') : '';
  if (current !== text) {
    console.error(`${target} is out of date: run node ${path.relative(process.cwd(), __filename)}`);
    process.exit(1);
  }
  console.log('coplan.tmLanguage.json is up to date');
} else {
  fs.writeFileSync(target, text);
  console.log(`wrote ${target}`);
}
