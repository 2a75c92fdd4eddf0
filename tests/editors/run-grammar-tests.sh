#!/usr/bin/env bash
# Tests of the VS Code package: the TextMate grammar's scope assertions (vscode-tmgrammar-test on
# editors/vscode/tests/*.test.task), the grammar over every .task file of the repository, the
# snippets, the language configuration and the language client (with the VS Code API stubbed).
# Runs from any directory. Exit 77 means skipped: node/npm are missing and cannot be installed.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
package="$(cd "$here/../../editors/vscode" && pwd)"

if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "node/npm not found: installing them with apt-get" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y nodejs npm >&2 || { apt-get update >&2 && apt-get install -y nodejs npm >&2; }
  else
    echo "SKIP: node and npm are needed for the editor grammar tests" >&2
    exit 77
  fi
fi

cd "$package"
if [ ! -d node_modules/vscode-tmgrammar-test ]; then
  npm ci --no-audit --no-fund
fi

status=0
node syntaxes/generate.js --check || status=1
./node_modules/.bin/vscode-tmgrammar-test --config package.json "tests/*.test.task" || status=1
node --test tests/ || status=1
exit "$status"
