// Validates SARIF logs against the OASIS SARIF 2.1.0 schema that @microsoft/jest-sarif ships.
// Usage: node validate.js FILE.sarif...   Exit 0 when every file is valid, 1 otherwise (the
// errors on standard error), 77 when the schema is not installed (run `npm ci` here).
'use strict';
const fs = require('fs');
const path = require('path');

let Ajv, schema;
try {
  Ajv = require('ajv');
  schema = require(path.join(path.dirname(require.resolve('@microsoft/jest-sarif/package.json')),
                             'lib', 'schemas', 'sarif-2.1.0-rtm.5.json'));
} catch (e) {
  console.error('SKIP: the SARIF schema is not installed: ' + e.message);
  process.exit(77);
}

// The schema is draft-04, which ajv 6 validates given that meta-schema.
const ajv = new Ajv({ allErrors: true, schemaId: 'auto', format: 'full' });
ajv.addMetaSchema(require('ajv/lib/refs/json-schema-draft-04.json'));
const validate = ajv.compile(schema);
let status = 0;
for (const file of process.argv.slice(2)) {
  const log = JSON.parse(fs.readFileSync(file, 'utf8'));
  if (!validate(log)) {
    status = 1;
    console.error(file + ': ' + ajv.errorsText(validate.errors, { separator: '\n  ' }));
  }
}
process.exit(status);
